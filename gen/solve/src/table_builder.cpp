#include "thrustlut/table_builder.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "thrustlut/atomic_file.hpp"
#include "thrustlut/capacity.hpp"
#include "thrustlut/objective.hpp"

namespace thrustlut {
namespace {

// Memory of generation besides the nodes, measured with ps on the paper layout at 17^3 (2 jobs,
// this machine kind): the parent with its libraries and HDF5 has an RSS of 21 MB, each worker
// (Ipopt and the MUMPS workspace kept by the mallopt settings below) 13 MB, partly shared with the
// parent; rounded up for layouts with more thrusters.
// A worker's exit status after it wrote its error into the shared header.
constexpr int kWorkerErrorStatus = 3;
constexpr std::uint64_t kFixedBytes = std::uint64_t{32} << 20;
constexpr std::uint64_t kWorkerBytes = std::uint64_t{24} << 20;

// One node's result as the workers write it into memory shared with the parent.
struct NodeRecord {
  double T[2 * kMaxThrusters];
  double target[3];
  double scale;
  double objective;
  double max_violation;
  double kkt_residual;
  std::int32_t iterations;
  std::int8_t status;
  std::int8_t path;
  std::uint8_t done;
};

struct SharedHeader {
  std::atomic<long> done_nodes;
  std::atomic<int> failed;
  char error[2048];
};

static_assert(std::atomic<long>::is_always_lock_free, "shared-memory progress counter needs lock-free atomics");

class SharedMemory {
 public:
  explicit SharedMemory(size_t bytes) : bytes_(bytes) {
    void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::runtime_error(std::string("mmap of worker results failed: ") + std::strerror(errno));
    ptr_ = p;
    std::memset(ptr_, 0, bytes_);
  }
  ~SharedMemory() { munmap(ptr_, bytes_); }
  SharedMemory(const SharedMemory&) = delete;
  SharedMemory& operator=(const SharedMemory&) = delete;
  void* get() const { return ptr_; }

 private:
  size_t bytes_;
  void* ptr_ = nullptr;
};

// One solved node into its shared-memory record.
void Record(const AllocationModel& model, const NodeSolution& s, NodeRecord* out) {
  NodeRecord& r = *out;
  // T~ = P tau_s + V2 c (paper 001 eq. (2)) for the node's target tau_s (tau unless saturated).
  const Eigen::VectorXd thrust = model.Thrust(s.target, Eigen::VectorXd(s.c));
  for (int k = 0; k < 2 * model.thrusters(); ++k) r.T[k] = thrust(k);
  for (int a = 0; a < 3; ++a) r.target[a] = s.target(a);
  r.scale = s.scale;
  r.objective = model.Objective(thrust);
  r.max_violation = s.max_violation;
  r.kkt_residual = s.kkt_residual;
  r.iterations = s.iterations;
  r.status = static_cast<std::int8_t>(s.status);
  r.path = static_cast<std::int8_t>(s.path);
  r.done = 1;
}

// Solves X-slice ix, serpentine over (iy, in), from a fresh solver so the result depends on the
// slice alone; records[0 .. ny * nn) receive the slice.
void SolveSlice(const AllocationModel& model, const Table& t, int ix, const BuildOptions& options,
                NodeRecord* records, std::atomic<long>* done) {
  NodeSolver solver(model, options.solver, t.layout.saturation);
  const int ny = static_cast<int>(t.axis_y.size());
  const int nn = static_cast<int>(t.axis_n.size());
  std::vector<qp::ActiveSet> active(static_cast<size_t>(ny) * nn);
  bool have_previous = false;
  qp::ActiveSet previous;
  for (int iy = 0; iy < ny; ++iy) {
    for (int j = 0; j < nn; ++j) {
      const int in = (iy % 2 == 0) ? j : nn - 1 - j;
      const Eigen::Vector3d tau(t.axis_x[static_cast<size_t>(ix)], t.axis_y[static_cast<size_t>(iy)],
                                t.axis_n[static_cast<size_t>(in)]);
      NodeSolution s;
      if (options.continuation && have_previous) {
        qp::ActiveSet guesses[2] = {previous, qp::ActiveSet()};
        int count = 1;
        if (iy > 0) guesses[count++] = active[static_cast<size_t>(iy - 1) * nn + in];
        s = solver.SolveWarm(tau, guesses, count);
      } else {
        s = solver.Solve(tau);
      }
      active[static_cast<size_t>(iy) * nn + in] = s.active;
      previous = s.active;
      have_previous = true;
      Record(model, s, &records[t.Index(0, iy, in)]);
      done->fetch_add(1, std::memory_order_relaxed);
    }
  }
}

// The owner of a shell node: the first face (in face order) whose grid holds the same direction.
// Edges and corners of the cube belong to two or three faces; their nodes are copied from the
// owner, so the duplicates are bit-identical whatever the continuation did on each face.
long ShellOwner(const Table& t, int face, int i, int j, int k) {
  const Eigen::Vector3d p = t.FaceDirection(face, i, j);
  const int m = static_cast<int>(t.face_axis.size());
  auto index_of = [&](double u) {
    for (int q = 0; q < m; ++q) {
      if (t.face_axis[static_cast<size_t>(q)] == u) return q;
    }
    return -1;
  };
  for (int f = 0; f < face; ++f) {
    const int a = f / 2;
    if (p(a) != (f % 2 == 0 ? 1.0 : -1.0)) continue;
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;
    const int fi = index_of(p(b));
    const int fj = index_of(p(c));
    if (fi >= 0 && fj >= 0) return t.ShellIndex(f, fi, fj, k);
  }
  return t.ShellIndex(face, i, j, k);
}

// Solves face f of a shell table: rows i, serpentine over j, shell by shell outwards; each node's
// guesses are the previous node's active set and the one of the same (j, k) in the previous row;
// records[0 .. M * M * K) receive the face.
// `models` has one model per shell level (bias-shell tables: the level's bias) or just one.
void SolveFace(const std::vector<AllocationModel>& models, const Table& t, int face, const BuildOptions& options,
               NodeRecord* records, std::atomic<long>* done) {
  std::vector<std::unique_ptr<NodeSolver>> solvers;
  for (const AllocationModel& model : models) {
    solvers.push_back(std::make_unique<NodeSolver>(model, options.solver, t.layout.saturation));
  }
  // Capacity shells: the outer level lies on the attainable set's boundary, where the feasible set
  // has (almost) no interior for an interior-point method: the exact dual active-set method solves it.
  std::unique_ptr<NodeSolver> boundary;
  if (t.is_capacity_shells()) boundary = std::make_unique<NodeSolver>(models.front(), SolverKind::kActiveSet, t.layout.saturation);
  const int m = static_cast<int>(t.face_axis.size());
  const int K = static_cast<int>(t.shells.size());
  std::vector<qp::ActiveSet> row(static_cast<size_t>(m) * K);
  bool have_previous = false;
  qp::ActiveSet previous;
  for (int i = 0; i < m; ++i) {
    for (int jj = 0; jj < m; ++jj) {
      const int j = (i % 2 == 0) ? jj : m - 1 - jj;
      for (int k = 0; k < K; ++k) {
        const long index = t.ShellIndex(face, i, j, k);
        const Eigen::Vector3d tau = t.TauAt(index);
        const size_t level = std::min(static_cast<size_t>(k), models.size() - 1);
        NodeSolver& solver = boundary && k == K - 1 ? *boundary : *solvers[level];
        const AllocationModel& model = models[level];
        NodeSolution s;
        if (options.continuation && have_previous) {
          qp::ActiveSet guesses[2] = {previous, qp::ActiveSet()};
          int count = 1;
          if (i > 0) guesses[count++] = row[static_cast<size_t>(j) * K + k];
          s = solver.SolveWarm(tau, guesses, count);
        } else {
          s = solver.Solve(tau);
        }
        row[static_cast<size_t>(j) * K + k] = s.active;
        previous = s.active;
        have_previous = true;
        Record(model, s, &records[t.ShellIndex(0, i, j, k)]);
        done->fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
}

std::string DescribeExit(int wstatus) {
  std::ostringstream s;
  if (WIFEXITED(wstatus)) {
    s << "exited with status " << WEXITSTATUS(wstatus);
  } else if (WIFSIGNALED(wstatus)) {
    s << "was killed by signal " << WTERMSIG(wstatus) << " (" << strsignal(WTERMSIG(wstatus)) << ")";
  } else {
    s << "ended abnormally";
  }
  return s.str();
}

}  // namespace

int DefaultJobs() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

Layout ResolveGrid(const Layout& layout, const AllocationModel& model) {
  Layout out = layout;
  const Eigen::Vector3d lo = model.AttainableMin();
  const Eigen::Vector3d hi = model.AttainableMax();
  GridAxis* axes[3] = {&out.grid.X, &out.grid.Y, &out.grid.N};
  const char* names[3] = {"X", "Y", "N"};
  for (int a = 0; a < 3; ++a) {
    if (!axes[a]->automatic) continue;
    if (layout.saturation == SaturationPolicy::kLeastSquares && layout.all_limited()) {
      // The least-squares policy answers every demand, also those in directions the set does not
      // reach (a one-sided set): a box symmetric about 0 that holds the attainable set.
      const double extent = std::max(std::fabs(lo(a)), std::fabs(hi(a)));
      if (extent > 0.0) {
        axes[a]->min = -extent;
        axes[a]->max = extent;
        axes[a]->automatic = false;
        continue;
      }
    }
    if (!(lo(a) < 0.0 && hi(a) > 0.0)) {
      std::ostringstream s;
      s.precision(17);
      s << layout.source << ": grid." << names[a] << ": the attainable set spans [" << lo(a) << ", " << hi(a)
        << "] along " << names[a] << ", which does not contain 0 inside: give grid." << names[a]
        << ".min and max, or turn thrusters so that both signs can be produced";
      throw InputError(s.str());
    }
    axes[a]->min = lo(a);
    axes[a]->max = hi(a);
    axes[a]->automatic = false;
  }
  return out;
}

namespace {

// States of a slot of slice records in the shared memory.
constexpr int kSlotFree = 0;  // the parent has taken the slice (or it was never filled)
constexpr int kSlotFull = 1;  // a worker has solved the slice into it

// Shell tables: directions on the cube's faces; without limits one shell at s = 1 (homogeneity),
// with limits K shells up to the attainable set's largest cube norm, graded towards it.
void SetShellGrid(const Layout& layout, const AllocationModel& model, Table* t) {
  t->face_axis = layout.grid.FaceValues();
  const GridAxis* axes[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
  for (int a = 0; a < 3; ++a) t->scale_axes[a] = layout.grid.Scale(a);
  t->axis_x = {axes[0]->min, axes[0]->max};
  t->axis_y = {axes[1]->min, axes[1]->max};
  t->axis_n = {axes[2]->min, axes[2]->max};
  if (!layout.limited()) {
    t->shells = {1.0};
    return;
  }
  double top = 0.0;
  if (layout.all_limited()) {
    const Eigen::Vector3d lo = model.AttainableMin(), hi = model.AttainableMax();
    for (int a = 0; a < 3; ++a) top = std::max(top, std::max(-lo(a), hi(a)) / t->scale_axes[a]);
  } else {
    top = 1.0;  // unbounded attainable set: the shells cover the box given in the layout
  }
  const int K = layout.grid.shells;
  if (layout.grid.radial == Radial::kCapacityFraction) {
    top = 1.0;  // rho_K = 1: the boundary itself
    // A biased objective's allocation at tau = 0 is its bias allocation, not 0: stored as level 0.
    if (layout.objective.kind == ObjectiveKind::kBiased) t->shells.push_back(0.0);
  }
  for (int k = 1; k <= K; ++k) {
    const double g = 1.0 - static_cast<double>(K - k) / K;
    t->shells.push_back(k == K ? top : top * (1.0 - (1.0 - g) * (1.0 - g)));
  }
}

// Biased objective (docs/allocation.md#biased-tables): the bias allocation B; a limited table
// holds the layout's level, a bias-shell table one level per shell.
void SetBiasedObjective(const Layout& layout, Table* t) {
  const BiasAllocation bias = ComputeBiasAllocation(layout);
  t->bias_pattern.assign(bias.B.data(), bias.B.data() + bias.B.size());
  if (!t->is_bias_shells()) return;
  double largest_scale = 0.0;
  for (double sa : t->scale_axes) largest_scale = std::max(largest_scale, sa);
  t->bias_reference = layout.objective.bias > 0.0 ? layout.objective.bias : kDefaultBiasReference * largest_scale;
  // Levels kappa: 0 (tau = 0, b = b_ref), K up to 1 (|tau|_c = kappa, b = b_ref), K more up
  // to 2 (|tau|_c = 1, b = (2 - kappa) b_ref; 2 is the quadratic objective's direction).
  const int K = layout.grid.shells;
  t->shells.assign(1, 0.0);
  for (int k = 1; k <= K; ++k) t->shells.push_back(k == K ? 1.0 : static_cast<double>(k) / K);
  for (int k = 1; k <= K; ++k) t->shells.push_back(k == K ? 2.0 : 1.0 + static_cast<double>(k) / K);
}

// The table without its per-node arrays: the layout with the grid resolved -> the model's
// matrices -> the grid's nodes (box axes or shells) -> the objective's data.
Table MakeHeader(const Layout& layout_in, const AllocationModel& model, const BuildOptions& options) {
  const Layout layout = ResolveGrid(layout_in, model);
  Table t;
  t.layout = layout;
  t.generator = std::string("thrustlut ") + Version();
  t.solver = ToString(options.solver);
  t.layout_sha256 = LayoutSha256(layout);
  t.A = model.A();
  t.P = model.P();
  t.V2 = model.V2();
  t.G = model.G();
  t.h = model.h();
  for (int i = 0; i < model.thrusters(); ++i) t.chords.push_back(model.chords(i));
  if (t.is_shells()) {
    SetShellGrid(layout, model, &t);
  } else {
    t.axis_x = layout.grid.X.Values();
    t.axis_y = layout.grid.Y.Values();
    t.axis_n = layout.grid.N.Values();
  }
  if (layout.objective.kind == ObjectiveKind::kBiased) SetBiasedObjective(layout, &t);
  t.SyncThrusterArrays();
  return t;
}

// Box tables stream: each worker owns two slots and refills one only once the parent has taken
// its slice, so memory holds 2 x jobs slices whatever the grid. Shell tables keep every face
// (their shared edges are copied between faces once all are solved).
bool Streams(const Table& t) { return !t.is_shells(); }
long SlotCount(const Table& t, int jobs) { return Streams(t) ? 2L * jobs : t.slices(); }
long SlotOf(const Table& t, int jobs, long s) { return Streams(t) ? (s % jobs) * 2 + (s / jobs) % 2 : s; }

// The memory a build shares with its workers: progress and the first failure, one state per slot,
// and the slots' node records (SlotCount slots of one slice each).
class SharedResults {
 public:
  SharedResults(long slots, long slice_nodes)
      : slice_nodes_(slice_nodes),
        state_bytes_((sizeof(std::atomic<int>) * static_cast<size_t>(slots) + 63) / 64 * 64),
        shm_(sizeof(SharedHeader) + state_bytes_ + sizeof(NodeRecord) * static_cast<size_t>(slots * slice_nodes)) {
    header_ = new (shm_.get()) SharedHeader();
    state_ = reinterpret_cast<std::atomic<int>*>(static_cast<char*>(shm_.get()) + sizeof(SharedHeader));
    for (long k = 0; k < slots; ++k) new (&state_[k]) std::atomic<int>(kSlotFree);
    records_ = reinterpret_cast<NodeRecord*>(static_cast<char*>(shm_.get()) + sizeof(SharedHeader) + state_bytes_);
  }
  static_assert(std::atomic<int>::is_always_lock_free, "shared-memory slot states need lock-free atomics");

  SharedHeader& header() const { return *header_; }
  std::atomic<int>& state(long slot) const { return state_[slot]; }
  bool full(long slot) const { return state_[slot].load(std::memory_order_acquire) == kSlotFull; }
  /// Every record; slot k holds records [k * slice_nodes, (k + 1) * slice_nodes).
  NodeRecord* records() const { return records_; }
  NodeRecord* slot(long k) const { return records_ + k * slice_nodes_; }

 private:
  long slice_nodes_;
  size_t state_bytes_;
  SharedMemory shm_;
  SharedHeader* header_ = nullptr;
  std::atomic<int>* state_ = nullptr;
  NodeRecord* records_ = nullptr;
};

// What every worker of a build solves, and where it puts the results.
struct WorkerTask {
  const Table& t;
  const std::vector<AllocationModel>& models;  // one per shell level (BiasLevelModels), or one
  const BuildOptions& options;
  const SharedResults& shared;
  int jobs;
};

// Worker w's life in its own process: slices w, w + jobs, ... each solved into its slot once the
// parent has taken what the slot held before. Ends the process.
[[noreturn]] void RunWorker(const WorkerTask& task, int w, pid_t parent) {
  const Table& t = task.t;
  const int jobs = task.jobs;
  const SharedResults& shared = task.shared;
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(4);
  // The parent's handler (kill the workers, remove the temporaries) is the parent's alone.
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
  // MUMPS (inside Ipopt) allocates and frees its workspace at every solve; by default glibc
  // hands that memory back to the kernel each time and faults it in again, which costs more
  // than the solve on these virtual machines. Keep freed memory in the worker instead.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
  SharedHeader& header = shared.header();
  try {
    for (long ix = w; ix < t.slices(); ix += jobs) {
      const long slot = SlotOf(t, jobs, ix);
      // Wait until the parent has taken the slice this slot held before.
      while (shared.state(slot).load(std::memory_order_acquire) != kSlotFree) {
        if (getppid() != parent) _exit(5);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      if (t.is_shells()) {
        SolveFace(task.models, t, static_cast<int>(ix), task.options, shared.slot(slot), &header.done_nodes);
      } else {
        SolveSlice(task.models.front(), t, static_cast<int>(ix), task.options, shared.slot(slot), &header.done_nodes);
      }
      shared.state(slot).store(kSlotFull, std::memory_order_release);
    }
  } catch (const std::exception& e) {
    if (header.failed.exchange(1) == 0) std::snprintf(header.error, sizeof header.error, "%s", e.what());
    _exit(kWorkerErrorStatus);
  }
  _exit(0);
}

// The worker processes of one build, registered to be killed on a signal until they are reaped.
class Workers {
 public:
  /// Forks task.jobs workers. Throws when a fork fails, after stopping those already started.
  void Start(const WorkerTask& task) {
    std::fflush(nullptr);  // children must not flush the parent's buffered output again
    const pid_t parent = getpid();
    for (int w = 0; w < task.jobs; ++w) {
      const pid_t pid = fork();
      if (pid < 0) {
        Stop();
        throw std::runtime_error(std::string("fork of a worker failed: ") + std::strerror(errno));
      }
      if (pid == 0) RunWorker(task, w, parent);
      pids_.push_back(pid);
      KillChildOnSignal(pid);
    }
    reaped_.assign(pids_.size(), false);
    running_ = pids_.size();
  }

  /// Kills and reaps every worker (the build is abandoned).
  void Stop() {
    for (pid_t p : pids_) kill(p, SIGKILL);
    for (pid_t p : pids_) waitpid(p, nullptr, 0);
    for (pid_t p : pids_) ForgetChildOnSignal(p);
  }

  /// Reaps the workers that have exited; each that did not exit with status 0 adds a problem.
  void ReapExited(std::vector<std::string>* problems) {
    for (size_t k = 0; k < pids_.size(); ++k) {
      if (reaped_[k]) continue;
      int wstatus = 0;
      const pid_t r = waitpid(pids_[k], &wstatus, WNOHANG);
      if (r == pids_[k]) {
        reaped_[k] = true;
        ForgetChildOnSignal(pids_[k]);
        --running_;
        // A worker that stops with its own error (exit 3) has said why in the shared header: only
        // an unexplained end (a signal, another status) is worth naming.
        const bool explained = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == kWorkerErrorStatus;
        if (!(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) && !explained) {
          problems->push_back("worker " + std::to_string(k + 1) + " " + DescribeExit(wstatus));
        }
      }
    }
  }

  size_t running() const { return running_; }

  /// Waits for every worker after the last slice (each exits once its slices are taken).
  void WaitAll() {
    for (size_t k = 0; k < pids_.size(); ++k) {
      if (!reaped_[k]) waitpid(pids_[k], nullptr, 0);
      ForgetChildOnSignal(pids_[k]);
    }
  }

 private:
  std::vector<pid_t> pids_;
  std::vector<bool> reaped_;
  size_t running_ = 0;
};

// Shell tables, once every face is solved: every duplicate of a shared edge or corner takes its
// owner face's record, bit for bit.
void CopyShellEdges(const Table& t, NodeRecord* records) {
  const int m = static_cast<int>(t.face_axis.size());
  const int K = static_cast<int>(t.shells.size());
  for (int f = 0; f < 6; ++f) {
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        for (int k = 0; k < K; ++k) {
          const long self = t.ShellIndex(f, i, j, k);
          const long owner = ShellOwner(t, f, i, j, k);
          if (owner != self) records[self] = records[owner];
        }
      }
    }
  }
}

// Takes slices out of their slots, in order, into the stream: statistics first, then the sink.
class SliceCollector {
 public:
  SliceCollector(const Table& t, const TableStream& stream, BuildStats* stats) : t_(t), stream_(stream), st_(*stats) {
    slice_.Resize(t.slice_nodes(), t.thrusters());
  }

  void Deliver(long s, const NodeRecord* in) {
    const long per = t_.slice_nodes();
    for (long k = 0; k < per; ++k) {
      const NodeRecord& r = in[k];
      if (!r.done) throw std::runtime_error("table generation failed: slice " + std::to_string(s) + " is incomplete");
      CopyRecord(r, static_cast<size_t>(k));
      CountRecord(r, s * per + k);
    }
    if (s == 0) TestStopPoint("solve");
    if (stream_.slice) stream_.slice(s, slice_);
  }

  /// The flat index of the first infeasible node delivered, -1 if none.
  long first_infeasible() const { return first_infeasible_; }

 private:
  void CopyRecord(const NodeRecord& r, size_t q) {
    const int w2 = 2 * t_.thrusters();
    for (int j = 0; j < w2; ++j) slice_.T[q * static_cast<size_t>(w2) + static_cast<size_t>(j)] = r.T[j];
    for (int a = 0; a < 3; ++a) slice_.target[q * 3 + static_cast<size_t>(a)] = r.target[a];
    slice_.scale[q] = r.scale;
    slice_.status[q] = r.status;
    slice_.path[q] = r.path;
    slice_.iterations[q] = r.iterations;
    slice_.objective[q] = r.objective;
    slice_.max_violation[q] = r.max_violation;
    slice_.kkt_residual[q] = r.kkt_residual;
  }

  void CountRecord(const NodeRecord& r, long node) {
    if (r.status == static_cast<std::int8_t>(NodeStatus::kInfeasible)) {
      ++st_.infeasible;
      if (first_infeasible_ < 0) first_infeasible_ = node;
    } else {
      if (r.status == static_cast<std::int8_t>(NodeStatus::kSaturated)) ++st_.saturated;
      st_.worst_violation = std::max(st_.worst_violation, r.max_violation);
      st_.worst_kkt_residual = std::max(st_.worst_kkt_residual, r.kkt_residual);
    }
    switch (static_cast<NodePath>(r.path)) {
      case NodePath::kContinuation: ++st_.by_continuation; break;
      case NodePath::kSolver: ++st_.by_solver; break;
      case NodePath::kExactFallback: ++st_.by_fallback; break;
      case NodePath::kBoundary: ++st_.by_boundary; break;
      case NodePath::kExact: ++st_.by_exact; break;
    }
  }

  const Table& t_;
  const TableStream& stream_;
  BuildStats& st_;
  TableSlice slice_;
  long first_infeasible_ = -1;
};

// Whether slice `next` can be delivered. Shell tables wait for every face, then copy the shared
// edges once (*copied).
bool SliceReady(const Table& t, int jobs, const SharedResults& shared, long next, bool* copied) {
  bool ready = shared.full(SlotOf(t, jobs, next));
  if (Streams(t) || !ready) return ready;
  for (long s = 0; s < t.slices() && ready; ++s) ready = shared.full(s);
  if (ready && !*copied) {
    CopyShellEdges(t, shared.records());
    *copied = true;
  }
  return ready;
}

// The parent's loop: delivers the slices in order as the workers fill them, and watches the
// workers. Returns the number of slices delivered: all of them, or fewer when a worker failed
// (*problems says how, or the shared header's error) or every worker ended without the next slice.
long CollectSlices(const Table& t, int jobs, const BuildOptions& options, const SharedResults& shared,
                   Workers* workers, SliceCollector* collector, std::vector<std::string>* problems) {
  const long slices = t.slices();
  long next = 0;  // the next slice to deliver, in order
  bool copied = false;  // shells: shared edges copied
  while (next < slices) {
    if (SliceReady(t, jobs, shared, next, &copied)) {
      collector->Deliver(next, shared.slot(SlotOf(t, jobs, next)));
      if (Streams(t)) shared.state(SlotOf(t, jobs, next)).store(kSlotFree, std::memory_order_release);
      ++next;
      continue;
    }
    workers->ReapExited(problems);
    if (shared.header().failed.load() != 0 || !problems->empty()) break;
    if (workers->running() == 0) {
      // Every worker ended but slice `next` never came (a MUMPS abort inside Ipopt ends a worker
      // with status 0): look once more, the last slice may have landed just before the exit.
      if (shared.full(SlotOf(t, jobs, next))) continue;
      break;
    }
    if (options.progress) options.progress(shared.header().done_nodes.load(), t.nodes());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return next;
}

// What to change when the exact method fails: nearly dependent constraint rows come from the
// thinnest sector (its two edges nearly one line).
std::string ThinnestSectorHint(const Layout& layout) {
  const Thruster* thinnest = nullptr;
  for (const Thruster& th : layout.thrusters) {
    if (th.type != ThrusterType::kAzimuth) continue;  // a tunnel has no sector, a 360 unit a full turn
    if (thinnest == nullptr || th.max_swing < thinnest->max_swing) thinnest = &th;
  }
  if (thinnest == nullptr) return "";
  std::ostringstream s;
  s << "the thinnest sector is thruster '" << thinnest->name << "' (max_swing_deg " << RadToDeg(thinnest->max_swing)
    << "): widen it, or choose --grid-points so that no node lies at this demand";
  return s.str();
}

[[noreturn]] void ThrowUnsolved(const Table& t, const SharedResults& shared, const std::vector<std::string>& problems,
                                long delivered_slices) {
  const long nodes = t.nodes();
  std::ostringstream s;
  s << "table generation failed";
  if (shared.header().failed.load() != 0) {
    const std::string error = shared.header().error;
    s << ": " << error;
    if (error.find("exact dual method failed") != std::string::npos) s << "; " << ThinnestSectorHint(t.layout);
  }
  for (const auto& p : problems) s << "; " << p;
  s << "; " << (nodes - delivered_slices * t.slice_nodes()) << " of " << nodes << " nodes were not solved";
  throw std::runtime_error(s.str());
}

void RequireFeasible(const Table& t, const BuildStats& st, long first_infeasible, const BuildOptions& options) {
  if (st.infeasible == 0 || options.allow_infeasible) return;
  const Eigen::Vector3d bad = t.TauAt(first_infeasible);
  std::ostringstream s;
  s.precision(17);
  s << t.layout.source << ": ";
  if (!options.configuration.empty()) s << options.configuration << ": ";
  s << st.infeasible << " of " << t.nodes()
    << " grid nodes are infeasible (no allocation within the sectors produces them), e.g. (X, Y, N) = ("
    << bad(0) << ", " << bad(1) << ", " << bad(2)
    << "); widen max_swing_deg, add or turn thrusters, shrink the grid, or pass --allow-infeasible to store "
       "them with status infeasible";
  if (t.layout.all_limited()) {
    s << ", or answer them by the nearest attainable force: saturation: {policy: least-squares} "
         "(docs/allocation.md#least-squares-saturation)";
  }
  throw InfeasibleLayoutError(s.str());
}

}  // namespace

int ResolveJobs(const Table& header, const BuildOptions& options) {
  const int jobs = options.jobs > 0 ? options.jobs : DefaultJobs();
  return static_cast<int>(std::min<long>(jobs, header.slices()));
}

Table PlanTable(const Layout& layout, const BuildOptions& options) {
  const AllocationModel model(layout);
  Table t = MakeHeader(layout, model, options);
  // As StreamTable resolves it: a capacity-shell header's nodes are placed by its capacities.
  if (t.is_capacity_shells()) ComputeCapacities(BiasLevelModels(t, model).front(), &t);
  return t;
}

MemoryEstimate EstimateBuildMemory(const Table& header, int jobs, bool keep_table) {
  MemoryEstimate e;
  const std::uint64_t per_slice = static_cast<std::uint64_t>(header.slice_nodes());
  const std::uint64_t nodes = static_cast<std::uint64_t>(header.nodes());
  const std::uint64_t w2 = 2 * static_cast<std::uint64_t>(header.thrusters());
  // Per node of a slice the parent holds one TableSlice (the stored arrays) and HDF5 holds a chunk
  // buffer plus its filtered copy of the largest dataset (T): 2 x 2n doubles.
  const std::uint64_t stored = 8 * (w2 + 3 + 1 + 3) + 1 + 1 + 4;
  e.bytes_per_node = keep_table ? stored + 8 * (w2 - 3) : 0;  // a Table adds c
  e.record_bytes = sizeof(NodeRecord);
  e.shared_bytes = static_cast<std::uint64_t>(SlotCount(header, jobs)) * per_slice * sizeof(NodeRecord);
  e.slice_bytes = per_slice * (stored + 2 * 8 * w2);
  e.fixed_bytes = kFixedBytes + static_cast<std::uint64_t>(jobs) * kWorkerBytes;
  e.bytes = e.fixed_bytes + e.shared_bytes + e.slice_bytes + nodes * e.bytes_per_node;
  return e;
}

// plan (the header: grid resolved) -> begin -> solve in the workers -> deliver the slices -> check.
Table StreamTable(const Layout& layout_in, const BuildOptions& options, const TableStream& stream, BuildStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const AllocationModel model(layout_in);
  Table t = MakeHeader(layout_in, model, options);
  const std::vector<AllocationModel> level_models = BiasLevelModels(t, model);
  // Before the workers fork (they read it), with the model the nodes are solved with (a biased
  // objective shifts the rows: the boundary node must be attainable in its own problem).
  if (t.is_capacity_shells()) ComputeCapacities(level_models.front(), &t);
  const int jobs = ResolveJobs(t, options);
  if (stream.begin) stream.begin(t);

  const SharedResults shared(SlotCount(t, jobs), t.slice_nodes());
  Workers workers;
  workers.Start(WorkerTask{t, level_models, options, shared, jobs});

  BuildStats st;
  st.nodes = t.nodes();
  st.jobs = jobs;
  SliceCollector collector(t, stream, &st);
  std::vector<std::string> problems;
  long delivered = 0;
  try {
    delivered = CollectSlices(t, jobs, options, shared, &workers, &collector, &problems);
  } catch (...) {
    workers.Stop();
    throw;
  }
  if (delivered < t.slices()) {
    workers.Stop();
    ThrowUnsolved(t, shared, problems, delivered);
  }
  workers.WaitAll();
  if (options.progress) options.progress(t.nodes(), t.nodes());

  st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats != nullptr) *stats = st;
  RequireFeasible(t, st, collector.first_infeasible(), options);
  return t;
}

Table BuildTable(const Layout& layout, const BuildOptions& options, BuildStats* stats) {
  Table table;
  TableStream stream;
  stream.begin = [&table](const Table& header) { table = header; };
  stream.slice = [&table](long s, const TableSlice& slice) { table.StoreSlice(s, slice); };
  StreamTable(layout, options, stream, stats);
  table.SyncCoefficients();
  return table;
}

}  // namespace thrustlut
