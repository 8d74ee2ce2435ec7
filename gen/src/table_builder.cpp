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

#include "thrustlut/objective.hpp"

namespace thrustlut {
namespace {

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
// slice alone.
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
      Record(model, s, &records[t.Index(ix, iy, in)]);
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
// guesses are the previous node's active set and the one of the same (j, k) in the previous row.
// `models` has one model per shell level (bias-shell tables: the level's bias) or just one.
void SolveFace(const std::vector<AllocationModel>& models, const Table& t, int face, const BuildOptions& options,
               NodeRecord* records, std::atomic<long>* done) {
  std::vector<std::unique_ptr<NodeSolver>> solvers;
  for (const AllocationModel& model : models) {
    solvers.push_back(std::make_unique<NodeSolver>(model, options.solver, t.layout.saturation));
  }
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
        NodeSolver& solver = *solvers[level];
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
        Record(model, s, &records[index]);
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

Table BuildTable(const Layout& layout_in, const BuildOptions& options, BuildStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  AllocationModel model(layout_in);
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
    // Directions on the cube's faces; without limits one shell at s = 1 (homogeneity), with limits
    // K shells up to the attainable set's largest cube norm, graded towards it.
    t.face_axis = layout.grid.FaceValues();
    const GridAxis* axes[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
    for (int a = 0; a < 3; ++a) t.scale_axes[a] = layout.grid.Scale(a);
    t.axis_x = {axes[0]->min, axes[0]->max};
    t.axis_y = {axes[1]->min, axes[1]->max};
    t.axis_n = {axes[2]->min, axes[2]->max};
    if (!layout.limited()) {
      t.shells = {1.0};
    } else {
      double top = 0.0;
      if (layout.all_limited()) {
        const Eigen::Vector3d lo = model.AttainableMin(), hi = model.AttainableMax();
        for (int a = 0; a < 3; ++a) top = std::max(top, std::max(-lo(a), hi(a)) / t.scale_axes[a]);
      } else {
        top = 1.0;  // unbounded attainable set: the shells cover the box given in the layout
      }
      const int K = layout.grid.shells;
      for (int k = 1; k <= K; ++k) {
        const double g = 1.0 - static_cast<double>(K - k) / K;
        t.shells.push_back(k == K ? top : top * (1.0 - (1.0 - g) * (1.0 - g)));
      }
    }
  } else {
    t.axis_x = layout.grid.X.Values();
    t.axis_y = layout.grid.Y.Values();
    t.axis_n = layout.grid.N.Values();
  }
  // Biased objective (docs/allocation.md#biased-tables): the bias allocation B; a limited table
  // holds the layout's level, a bias-shell table one level per shell.
  if (layout.objective.kind == ObjectiveKind::kBiased) {
    const BiasAllocation bias = ComputeBiasAllocation(layout);
    t.bias_pattern.assign(bias.B.data(), bias.B.data() + bias.B.size());
    if (t.is_bias_shells()) {
      double largest_scale = 0.0;
      for (double sa : t.scale_axes) largest_scale = std::max(largest_scale, sa);
      t.bias_reference = layout.objective.bias > 0.0 ? layout.objective.bias : kDefaultBiasReference * largest_scale;
      // Levels kappa: 0 (tau = 0, b = b_ref), K up to 1 (|tau|_c = kappa, b = b_ref), K more up
      // to 2 (|tau|_c = 1, b = (2 - kappa) b_ref; 2 is the quadratic objective's direction).
      const int K = layout.grid.shells;
      t.shells.assign(1, 0.0);
      for (int k = 1; k <= K; ++k) t.shells.push_back(static_cast<double>(k) / K);
      for (int k = 1; k <= K; ++k) t.shells.push_back(k == K ? 2.0 : 1.0 + static_cast<double>(k) / K);
      t.shells[static_cast<size_t>(K)] = 1.0;
    }
  }
  t.SyncThrusterArrays();
  const std::vector<AllocationModel> level_models = BiasLevelModels(t, model);
  const long nodes = t.nodes();
  const int w2 = 2 * t.thrusters();

  const int nx = t.is_shells() ? 6 : static_cast<int>(t.axis_x.size());  // slices
  int jobs = options.jobs > 0 ? options.jobs : DefaultJobs();
  if (jobs > nx) jobs = nx;

  const size_t bytes = sizeof(SharedHeader) + sizeof(NodeRecord) * static_cast<size_t>(nodes);
  SharedMemory shm(bytes);
  auto* header = new (shm.get()) SharedHeader();
  auto* records = reinterpret_cast<NodeRecord*>(static_cast<char*>(shm.get()) + sizeof(SharedHeader));

  std::fflush(nullptr);  // children must not flush the parent's buffered output again
  const pid_t parent = getpid();
  std::vector<pid_t> workers;
  for (int w = 0; w < jobs; ++w) {
    const pid_t pid = fork();
    if (pid < 0) {
      for (pid_t p : workers) kill(p, SIGKILL);
      for (pid_t p : workers) waitpid(p, nullptr, 0);
      throw std::runtime_error(std::string("fork of a worker failed: ") + std::strerror(errno));
    }
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(4);
      // MUMPS (inside Ipopt) allocates and frees its workspace at every solve; by default glibc
      // hands that memory back to the kernel each time and faults it in again, which costs more
      // than the solve on these virtual machines. Keep freed memory in the worker instead.
      mallopt(M_MMAP_THRESHOLD, 64 << 20);
      mallopt(M_TRIM_THRESHOLD, 256 << 20);
      mallopt(M_TOP_PAD, 16 << 20);
      try {
        for (int ix = w; ix < nx; ix += jobs) {
          if (t.is_shells()) {
            SolveFace(level_models, t, ix, options, records, &header->done_nodes);
          } else {
            SolveSlice(level_models.front(), t, ix, options, records, &header->done_nodes);
          }
        }
      } catch (const std::exception& e) {
        if (header->failed.exchange(1) == 0) std::snprintf(header->error, sizeof header->error, "%s", e.what());
        _exit(3);
      }
      _exit(0);
    }
    workers.push_back(pid);
  }

  std::vector<std::string> problems;
  size_t running = workers.size();
  std::vector<bool> reaped(workers.size(), false);
  while (running > 0) {
    for (size_t k = 0; k < workers.size(); ++k) {
      if (reaped[k]) continue;
      int wstatus = 0;
      const pid_t r = waitpid(workers[k], &wstatus, WNOHANG);
      if (r == workers[k]) {
        reaped[k] = true;
        --running;
        if (!(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0)) {
          problems.push_back("worker " + std::to_string(k + 1) + " " + DescribeExit(wstatus));
        }
      }
    }
    if (options.progress) options.progress(header->done_nodes.load(), nodes);
    if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  std::string failure;
  if (header->failed.load() != 0) failure = header->error;
  long missing = 0;
  for (long k = 0; k < nodes; ++k) missing += records[k].done ? 0 : 1;
  if (!failure.empty() || !problems.empty() || missing > 0) {
    std::ostringstream s;
    s << "table generation failed";
    if (!failure.empty()) s << ": " << failure;
    for (const auto& p : problems) s << "; " << p;
    // A MUMPS abort inside Ipopt ends a worker with status 0; the missing nodes reveal it.
    if (missing > 0) s << "; " << missing << " of " << nodes << " nodes were not solved";
    throw std::runtime_error(s.str());
  }

  if (t.is_shells()) {
    // Shared edges and corners: every duplicate takes its owner face's record, bit for bit.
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
  t.T.resize(static_cast<size_t>(nodes) * w2);
  t.target.resize(static_cast<size_t>(nodes) * 3);
  t.scale.resize(static_cast<size_t>(nodes));
  t.status.resize(static_cast<size_t>(nodes));
  t.path.resize(static_cast<size_t>(nodes));
  t.iterations.resize(static_cast<size_t>(nodes));
  t.objective.resize(static_cast<size_t>(nodes));
  t.max_violation.resize(static_cast<size_t>(nodes));
  t.kkt_residual.resize(static_cast<size_t>(nodes));
  BuildStats st;
  st.nodes = nodes;
  st.jobs = jobs;
  long first_infeasible = -1;
  for (long k = 0; k < nodes; ++k) {
    const NodeRecord& r = records[k];
    for (int j = 0; j < w2; ++j) t.T[static_cast<size_t>(k) * w2 + j] = r.T[j];
    for (int a = 0; a < 3; ++a) t.target[static_cast<size_t>(k) * 3 + a] = r.target[a];
    t.scale[static_cast<size_t>(k)] = r.scale;
    t.status[static_cast<size_t>(k)] = r.status;
    t.path[static_cast<size_t>(k)] = r.path;
    t.iterations[static_cast<size_t>(k)] = r.iterations;
    t.objective[static_cast<size_t>(k)] = r.objective;
    t.max_violation[static_cast<size_t>(k)] = r.max_violation;
    t.kkt_residual[static_cast<size_t>(k)] = r.kkt_residual;
    if (r.status == static_cast<std::int8_t>(NodeStatus::kInfeasible)) {
      ++st.infeasible;
      if (first_infeasible < 0) first_infeasible = k;
    } else {
      if (r.status == static_cast<std::int8_t>(NodeStatus::kSaturated)) ++st.saturated;
      st.worst_violation = std::max(st.worst_violation, r.max_violation);
      st.worst_kkt_residual = std::max(st.worst_kkt_residual, r.kkt_residual);
    }
    switch (static_cast<NodePath>(r.path)) {
      case NodePath::kContinuation: ++st.by_continuation; break;
      case NodePath::kSolver: ++st.by_solver; break;
      case NodePath::kExactFallback: ++st.by_fallback; break;
      case NodePath::kBoundary: ++st.by_boundary; break;
    }
  }
  t.SyncCoefficients();
  st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats != nullptr) *stats = st;

  if (st.infeasible > 0 && !options.allow_infeasible) {
    const Eigen::Vector3d bad = t.TauAt(first_infeasible);
    std::ostringstream s;
    s.precision(17);
    s << layout.source << ": " << st.infeasible << " of " << nodes
      << " grid nodes are infeasible (no allocation within the sectors produces them), e.g. (X, Y, N) = ("
      << bad(0) << ", " << bad(1) << ", " << bad(2)
      << "); widen max_swing_deg, add or turn thrusters, shrink the grid, or pass --allow-infeasible to store "
         "them with status infeasible";
    throw InfeasibleLayoutError(s.str());
  }
  return t;
}

}  // namespace thrustlut
