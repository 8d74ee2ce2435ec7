// thrustlut generate LAYOUT.yaml: the table of a layout, as HDF5 and generated headers (issue 2).
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "generate_progress.hpp"
#include "thrustlut/codegen.hpp"
#include "thrustlut/atomic_file.hpp"
#include "thrustlut/pieces.hpp"
#include "thrustlut/failure_set_builder.hpp"
#include "thrustlut/table_builder.hpp"
#include "thrustlut/table_set_builder.hpp"
#include "thrustlut/table_check.hpp"
#include "thrustlut/table_io.hpp"

namespace thrustlut::cli {
namespace {

struct GenerateOptions {
  std::string layout;
  std::string output;
  std::string cpp;
  std::string c_header;
  std::string solver = "ipopt";
  std::string saturation;  // empty: the layout's
  std::string grid_kind;   // empty: the layout's
  std::string name;        // empty: the layout's
  int grid_points = 0;
  int face_points = 0;
  int jobs = 0;
  bool allow_infeasible = false;
  bool no_continuation = false;
  bool quiet = false;
  bool strict = false;     // --strict: unit slips are errors
  std::string max_memory;  // --max-memory; empty: MemAvailable of /proc/meminfo
  bool failure_tables = false;  // --failure-tables: a failure set (format 4; 5 for a pieced layout)
  bool no_failure_tables = false;  // --no-failure-tables: the intact table alone, whatever the layout's groups
};

// MemAvailable of /proc/meminfo (bytes), 0 if unknown.
std::uint64_t MemAvailable() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024;
  }
  return 0;
}

// Generated header text per node (bytes), measured on the paper table 33^3: the C++ and the C
// header are 4.66 MB each for 35,937 nodes (130 bytes per node); each text is built in an
// ostringstream and copied once, and both are held until the commit: 2 x 2 x 130.
constexpr std::uint64_t kHeaderTextBytesPerNode = 2 * 2 * 130;

std::string AxisText(const GridAxis& a) {
  std::ostringstream s;
  s << a.points << " on [" << a.min << ", " << a.max << "]";
  return s.str();
}

// ---------------------------------------------------------------- load

// The layout file with the command line's overrides, each validated as the layout file is.
Layout LoadLayoutWithOverrides(const GenerateOptions& o) {
  Layout layout = LoadLayout(o.layout);
  // --name decides the C++ namespace and C prefix; a layout name spelling the same identifier
  // ("quad-azimuth" for quad_azimuth) is kept as it is.
  if (!o.name.empty() && CppIdentifier(o.name) != CppIdentifier(layout.name)) {
    layout.name = o.name;
    ValidateLayout(layout);
  }
  if (o.grid_points > 0) {
    layout.grid.X.points = layout.grid.Y.points = layout.grid.N.points = o.grid_points;
    ValidateLayout(layout);
  }
  if (!o.grid_kind.empty()) {
    layout.grid.kind = o.grid_kind == "shells" ? GridKind::kShells : GridKind::kBox;
    // An explicit kind means box or cube-norm shells; a layout that named no grid gets their defaults.
    if (layout.grid.defaulted) {
      const Grid defaults;
      layout.grid.face_points = defaults.face_points;
      layout.grid.shells = defaults.shells;
    }
    layout.grid.radial = Radial::kCubeNorm;
    ValidateLayout(layout);
  }
  if (o.face_points > 0) {
    if (layout.grid.kind != GridKind::kShells) throw InputError("--face-points applies to grid kind shells only");
    layout.grid.face_points = o.face_points;
  }
  if (!o.saturation.empty()) {
    layout.saturation = o.saturation == "yaw-first"       ? SaturationPolicy::kYawFirst
                        : o.saturation == "least-squares" ? SaturationPolicy::kLeastSquares
                                                          : SaturationPolicy::kDirection;
    if (layout.saturation == SaturationPolicy::kLeastSquares) {
      if (!layout.all_limited()) {
        throw InputError("--saturation least-squares needs max_thrust on every thruster of " + layout.source);
      }
      if (layout.grid.kind == GridKind::kShells && !layout.grid.defaulted) {
        throw InputError("--saturation least-squares needs a box grid: " + layout.source + " names shells");
      }
      layout = WithLeastSquaresSaturation(layout);
    }
  }
  return layout;
}

// The files the command writes: the HDF5 table first, then --cpp and --c-header if given.
std::vector<std::string> OutputPaths(const GenerateOptions& o, const Layout& layout) {
  std::vector<std::string> outputs = {o.output.empty() ? layout.name + ".h5" : o.output};
  if (!o.cpp.empty()) outputs.push_back(o.cpp);
  if (!o.c_header.empty()) outputs.push_back(o.c_header);
  return outputs;
}

// Checked before any node is solved, so that a long run is not lost at the end.
void RequireWritableOutputs(const GenerateOptions& o, const std::string& output) {
  RequireWritableFolder(output, "-o");
  if (!o.cpp.empty()) RequireWritableFolder(o.cpp, "--cpp");
  if (!o.c_header.empty()) RequireWritableFolder(o.c_header, "--c-header");
}

BuildOptions MakeBuildOptions(const GenerateOptions& o, const std::shared_ptr<Progress>& progress) {
  BuildOptions options;
  options.solver = ParseSolverKind(o.solver);
  options.continuation = !o.no_continuation;
  options.jobs = o.jobs;
  options.allow_infeasible = o.allow_infeasible;
  options.progress = [progress](long done, long total) { (*progress)(done, total); };
  return options;
}

// A signal stops the workers and removes the temporaries; a file size limit makes write() fail
// with EFBIG (reported with the file's name) instead of killing the process with SIGXFSZ.
void PrepareForWriting(const GenerateOptions& o, const std::vector<std::string>& outputs) {
  InstallInterruptHandlers();
  std::signal(SIGXFSZ, SIG_IGN);
  for (const std::string& path : outputs) {
    for (const std::string& stale : RemoveStaleTemporaries(path)) {
      if (!o.quiet) std::cerr << "generate: removed " << stale << ", left by a run that was killed\n";
    }
  }
}

// ---------------------------------------------------------------- estimate

// The memory generation may take (bytes; 0: unknown, no limit): --max-memory or MemAvailable.
struct MemoryLimit {
  std::uint64_t bytes = 0;
  bool given = false;  // by --max-memory
};

MemoryLimit MemoryLimitOf(const GenerateOptions& o) {
  if (o.max_memory.empty()) return {MemAvailable(), false};
  return {ParseByteSize(o.max_memory, "--max-memory"), true};
}

// What a build of the resolved header costs, estimated before any worker starts.
struct BuildEstimate {
  int jobs = 0;
  MemoryEstimate memory;
  double seconds = 0.0;
  SaturationSample sample;
};

BuildEstimate EstimateBuild(const Table& header, const BuildOptions& options, bool keep_table) {
  BuildEstimate e;
  e.jobs = ResolveJobs(header, options);
  e.memory = EstimateBuildMemory(header, e.jobs, keep_table);
  if (keep_table) {
    e.memory.bytes_per_node += kHeaderTextBytesPerNode;
    e.memory.bytes += static_cast<std::uint64_t>(header.nodes()) * kHeaderTextBytesPerNode;
  }
  e.sample = SampleSaturation(header);
  e.seconds = EstimateBuildSeconds(header, options, e.sample);
  return e;
}

// Refuses a table whose estimated memory exceeds the limit, naming where the memory goes and what
// shrinks it.
void RequireMemory(const Table& header, const BuildEstimate& e, const MemoryLimit& limit, bool keep_table) {
  const MemoryEstimate& m = e.memory;
  if (limit.bytes == 0 || m.bytes <= limit.bytes) return;
  std::ostringstream s;
  s << "the table of " << header.nodes() << " nodes needs about " << FormatBytes(m.bytes) << " of memory but "
    << FormatBytes(limit.bytes) << " "
    << (limit.given ? "is allowed (--max-memory)" : "is available (MemAvailable in /proc/meminfo)") << ": ";
  if (m.bytes_per_node > 0) {
    s << FormatBytes(m.bytes_per_node * static_cast<std::uint64_t>(header.nodes())) << " for the whole table ("
      << m.bytes_per_node << " bytes per node" << (keep_table ? ", kept for --cpp/--c-header" : "") << "), ";
  }
  s << FormatBytes(m.shared_bytes + m.slice_bytes) << " for "
    << (header.is_shells() ? std::string("the worker results of all 6 faces")
                           : "2 x " + std::to_string(e.jobs) + " X-slices in flight")
    << " of " << header.slice_nodes() << " nodes each, " << FormatBytes(m.fixed_bytes) << " for " << e.jobs
    << (e.jobs == 1 ? " worker" : " workers") << " and the libraries. Shrink the grid (--grid-points N";
  if (header.is_shells()) s << ", --face-points M";
  s << ")";
  if (keep_table) s << ", leave out --cpp/--c-header (-o alone streams box grids)";
  if (e.jobs > 1) s << ", use fewer --jobs";
  s << " or raise --max-memory";
  throw InputError(s.str());
}

// ---------------------------------------------------------------- disk

// The outputs' estimated sizes per filesystem (st_dev of the folder), with its free space.
struct DiskUse {
  std::string folder;           // the first output's folder on this filesystem
  dev_t device = 0;
  std::uint64_t needed = 0;     // bytes: the HDF5 file's and the headers' estimates
  std::uint64_t free = 0;       // statvfs f_bavail x f_frsize (what an unprivileged writer may use)
  std::vector<std::string> files;
};

std::string FolderOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

// Every output is written whole into a temporary beside it before any is renamed, so each
// filesystem needs the sum of its outputs' sizes free (an existing output is replaced only at the end).
std::vector<DiskUse> EstimateDisk(const Table& header, const std::vector<std::string>& outputs) {
  std::vector<DiskUse> uses;
  for (size_t k = 0; k < outputs.size(); ++k) {
    const std::uint64_t bytes = k == 0 ? EstimateTableFileBytes(header) : EstimateHeaderBytes(header);
    const std::string folder = FolderOf(outputs[k]);
    struct stat st {};
    struct statvfs vfs {};
    if (stat(folder.c_str(), &st) != 0 || statvfs(folder.c_str(), &vfs) != 0) continue;  // checked writable before
    DiskUse* use = nullptr;
    for (DiskUse& u : uses) {
      if (u.device == st.st_dev) use = &u;
    }
    if (use == nullptr) {
      uses.push_back({folder, st.st_dev, 0, static_cast<std::uint64_t>(vfs.f_bavail) * vfs.f_frsize, {}});
      use = &uses.back();
    }
    use->needed += bytes;
    use->files.push_back(outputs[k]);
  }
  return uses;
}

std::uint64_t TotalNeeded(const std::vector<DiskUse>& uses) {
  std::uint64_t total = 0;
  for (const DiskUse& u : uses) total += u.needed;
  return total;
}

// Refuses up front a table whose files would not fit, rather than hours later.
void RequireDisk(const Table& header, const std::vector<DiskUse>& uses) {
  for (const DiskUse& u : uses) {
    if (u.needed <= u.free) continue;
    std::ostringstream s;
    s << u.files.front();
    for (size_t k = 1; k < u.files.size(); ++k) s << ", " << u.files[k];
    s << ": the table of " << header.nodes() << " nodes needs about " << u.needed << " bytes (" << FormatBytes(u.needed)
      << ") on the filesystem of '" << u.folder << "' but " << u.free << " bytes (" << FormatBytes(u.free)
      << ") are free there (statvfs): free space, write elsewhere (-o, --cpp, --c-header) or shrink the grid "
         "(--grid-points N"
      << (header.is_shells() ? ", --face-points M" : "") << ")";
    throw InputError(s.str());
  }
}

void PrintPlan(const GenerateOptions& o, const BuildOptions& options, const Table& header, const BuildEstimate& e,
               const MemoryLimit& limit, const std::vector<DiskUse>& disk) {
  if (o.quiet) return;
  const std::string limit_text = limit.given ? "allowed by --max-memory" : "available (MemAvailable)";
  std::cerr << std::fixed << std::setprecision(0) << "generate: " << header.nodes() << " nodes in " << header.slices()
            << " slices on " << e.jobs << (e.jobs == 1 ? " job" : " jobs") << "; estimated memory "
            << FormatBytes(e.memory.bytes) << " (" << FormatBytes(limit.bytes) << " " << limit_text
            << "), time about " << std::setprecision(e.seconds < 10 ? 1 : 0) << e.seconds << " s ("
            << (options.continuation ? "continuation" : o.solver + " at every node");
  if (e.sample.sampled > 0) {
    std::cerr << "; " << e.sample.saturated << " of " << e.sample.sampled << " sampled nodes saturated";
    if (e.sample.saturated > 0) {
      std::cerr << std::setprecision(2) << ", " << 1e3 * e.sample.saturated_node_seconds << " ms each";
    }
  }
  std::cerr << std::setprecision(0) << "), files about "
            << FormatBytes(TotalNeeded(disk));
  for (const DiskUse& u : disk) std::cerr << " (" << FormatBytes(u.free) << " free in " << u.folder << ")";
  std::cerr << "\n";
}

// ---------------------------------------------------------------- write

// Where the solved slices go. Box grids with -o only stream: X-slices go to the file as the
// workers finish them, in order. Generated headers need the whole table in memory. Every output is
// complete and synced before the first is renamed: all of them or none.
class TableOutputs {
 public:
  TableOutputs(const GenerateOptions& o, std::string output)
      : o_(o), output_(std::move(output)), keep_table_(!o.cpp.empty() || !o.c_header.empty()) {}

  bool keep_table() const { return keep_table_; }
  /// The header, and with keep_table() every node.
  const Table& table() const { return table_; }
  /// Accumulated as the slices pass (a streamed table is never whole in memory).
  const Amplification& amplification() const { return amp_; }

  void Begin(const Table& header) {
    table_ = header;
    h5_ = std::make_unique<AtomicOutput>(output_);
    writer_ = std::make_unique<TableFileWriter>(header, h5_->temp_path(), output_);
  }

  void Slice(long s, const TableSlice& slice) {
    if (amp_.per_thruster.empty()) amp_ = Amplification::For(table_);
    amp_.Add(slice.T.data(), slice.status.data(), slice.target.data(), static_cast<long>(slice.status.size()),
             s * table_.slice_nodes());
    writer_->WriteSlice(s, slice);
    if (s == 0) TestStopPoint("write");  // slice 0 is flushed into the temporary file
    if (keep_table_) table_.StoreSlice(s, slice);
  }

  void Commit() {
    writer_->Close();
    writer_.reset();
    std::vector<std::unique_ptr<AtomicOutput>> texts;
    if (keep_table_) {
      table_.SyncCoefficients();
      if (!o_.cpp.empty()) {
        texts.push_back(std::make_unique<AtomicOutput>(o_.cpp));
        texts.back()->Write(GenerateCppHeader(table_));
      }
      if (!o_.c_header.empty()) {
        texts.push_back(std::make_unique<AtomicOutput>(o_.c_header));
        texts.back()->Write(GenerateCHeader(table_));
      }
    }
    h5_->Sync();
    for (auto& t : texts) t->Sync();
    h5_->Commit();
    for (auto& t : texts) t->Commit();
  }

 private:
  const GenerateOptions& o_;
  std::string output_;
  bool keep_table_;
  Table table_;
  Amplification amp_;
  std::unique_ptr<AtomicOutput> h5_;
  std::unique_ptr<TableFileWriter> writer_;
};

// ---------------------------------------------------------------- report

// Even with --quiet: an extreme amplification usually means a wrong unit in the layout.
void WarnOfAmplification(const Layout& layout, const Table& table, const Amplification& amp) {
  if (!(amp.max() > kAmplificationWarning)) return;
  std::cerr << "thrustlut generate: warning: " << layout.source << ": a thruster gives up to " << std::setprecision(3)
            << amp.max() << "x the demanded force (max |T_i| / |tau|_L: " << amp.ToText(table.layout) << "; above "
            << kAmplificationWarning << " no sound layout goes): is a max_swing_deg or mount_angle_deg given in radians?\n";
}

// The summary's grid line(s): `table`'s grid, with automatic axes resolved to the attainable box;
// `layout`'s says which axes were automatic.
void PrintGrid(const Layout& layout, const Table& table, std::ostringstream& s) {
  const Grid& grid = table.layout.grid;
  if (table.is_bias_shells()) {
    s << "  grid              bias shells: 6 faces x " << table.face_axis.size() << " x " << table.face_axis.size()
      << " (" << (grid.equiangular ? "equiangular" : "uniform") << ") x " << table.shells.size()
      << " levels of |tau| : b (every demand and every run-time bias level), S = (" << table.scale_axes[0] << ", "
      << table.scale_axes[1] << ", " << table.scale_axes[2] << ")";
  } else if (table.is_shells()) {
    s << "  grid              shells: 6 faces x " << table.face_axis.size() << " x " << table.face_axis.size() << " ("
      << (grid.equiangular ? "equiangular" : "uniform") << ") x " << table.shells.size() << " shell"
      << (table.shells.size() == 1 ? " (homogeneous: every magnitude)" : "s up to cube norm ") ;
    if (table.shells.size() > 1) s << table.shells.back();
    s << ", S = (" << table.scale_axes[0] << ", " << table.scale_axes[1] << ", " << table.scale_axes[2] << ")";
  } else {
    s << "  grid              X " << AxisText(grid.X) << ", Y " << AxisText(grid.Y) << ", N " << AxisText(grid.N);
  }
  const GridAxis* given[3] = {&layout.grid.X, &layout.grid.Y, &layout.grid.N};
  bool automatic = false;
  for (const GridAxis* a : given) automatic = automatic || a->automatic;
  s << (automatic ? "\n                    (axes without min/max span the attainable set's bounding box)" : "") << "\n";
}

void PrintSummary(const GenerateOptions& o, const Layout& layout, const std::string& output, const Table& table,
                  const BuildStats& stats, const Amplification& amp) {
  std::ostringstream s;
  s << "thrustlut generate: " << layout.name << " (" << table.thrusters() << " thrusters, from " << layout.source
    << ")\n";
  PrintGrid(layout, table, s);
  if (table.layout.limited()) {
    s << "  thrust limits     polygon of " << table.layout.polygon_chords << " chords per turn (capacity loss <= "
      << std::setprecision(3) << 100.0 * (1.0 - std::cos(3.14159265358979323846 / table.layout.polygon_chords))
      << " %), saturation policy " << ToString(table.layout.saturation) << "\n";
    s << "  saturated         " << stats.saturated << " nodes beyond the attainable set\n";
  }
  s << "  objective         " << ObjectiveText(table) << "\n";
  s << "  nodes             " << stats.nodes << " (continuation " << stats.by_continuation << ", " << o.solver << " "
    << stats.by_solver << ", exact fallback " << stats.by_fallback;
  if (stats.by_boundary > 0) s << ", saturation boundary " << stats.by_boundary;
  if (stats.by_exact > 0) s << ", exact " << stats.by_exact;
  s << ")\n";
  s << "  infeasible        " << stats.infeasible << "\n";
  s << std::setprecision(3);
  s << "  amplification     " << amp.ToText(table.layout) << " (max |T_i| / |tau|_L, L = " << amp.reference_length
    << " m)\n";
  s << "  worst violation   " << stats.worst_violation << " (force units; max over stored nodes of (G T~ - h)_i)\n";
  s << "  worst KKT resid.  " << stats.worst_kkt_residual << "\n";
  s << "  wall time         " << std::fixed << std::setprecision(2) << stats.wall_seconds << " s (" << stats.jobs
    << (stats.jobs == 1 ? " job" : " jobs") << ")\n";
  s << "  layout sha256     " << table.layout_sha256 << "\n";
  s << "  wrote             " << output;
  if (!o.cpp.empty()) s << ", " << o.cpp;
  if (!o.c_header.empty()) s << ", " << o.c_header;
  s << "\n";
  std::cout << s.str();
}

// ---------------------------------------------------------------- the command

// ---------------------------------------------------------------- combination sets

std::string Deg(double rad) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << RadToDeg(rad);
  return s.str();
}

// Per pieced thruster: its pieces (body-frame sectors) and how often the best answer used each.
void PrintPieces(const Layout& layout, const SetBuildStats& st, std::ostringstream& s) {
  for (size_t i = 0; i < layout.thrusters.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    if (!t.pieced()) continue;
    const std::vector<Piece> pieces = Pieces(t);
    s << "  pieces            " << t.name << ":";
    for (size_t p = 0; p < pieces.size(); ++p) {
      const double share = st.compared_nodes > 0 ? 100.0 * st.piece_nodes[i][p] / st.compared_nodes : 0.0;
      s << (p ? ";" : "") << " " << p << " [" << Deg(pieces[p].centre - pieces[p].half_width) << ", "
        << Deg(pieces[p].centre + pieces[p].half_width) << "] deg " << std::fixed << std::setprecision(1) << share << " %";
    }
    s << " of " << st.compared_nodes << " nodes\n";
  }
}

// A layout with non-convex allowed sets: every combination's table, pruned, into one set file
// (docs/allocation.md#combinations). The set is held in memory (each table is small: the default
// capacity grid has 8,664 nodes).
void RunGenerateSet(const GenerateOptions& o, const Layout& layout, const std::vector<std::string>& outputs) {
  const std::string& output = outputs.front();
  auto progress = std::make_shared<Progress>(o.quiet);
  const BuildOptions options = MakeBuildOptions(o, progress);
  PrepareForWriting(o, outputs);
  if (!o.quiet) {
    std::cout << "thrustlut generate: " << layout.name << ": non-convex allowed sets: " << CombinationCount(layout)
              << " combinations of convex pieces, one table each, then pruned\n" << std::flush;
  }
  SetBuildStats st;
  const TableSet set = BuildTableSet(layout, options, &st);
  // As for failure sets: the headers are committed only after the HDF5 file is written.
  std::vector<std::unique_ptr<AtomicOutput>> headers;
  if (!o.cpp.empty()) {
    headers.push_back(std::make_unique<AtomicOutput>(o.cpp));
    headers.back()->Write(GenerateCppSetHeader(set));
  }
  if (!o.c_header.empty()) {
    headers.push_back(std::make_unique<AtomicOutput>(o.c_header));
    headers.back()->Write(GenerateCSetHeader(set));
  }
  for (auto& h : headers) h->Sync();
  WriteTableSet(set, output);
  for (auto& h : headers) h->Commit();
  if (o.quiet) return;
  std::ostringstream s;
  s << "thrustlut generate: " << layout.name << " (" << layout.thrusters.size() << " thrusters, from " << layout.source
    << ")\n";
  PrintGrid(layout, set.tables.front(), s);
  if (st.box_fallback) {
    s << "                    (default box: some combination of pieces cannot push every way, which capacity\n"
         "                    shells need; give a grid to choose another)\n";
  }
  s << "  combinations      " << st.retained << " retained of " << st.enumerated
    << " enumerated (pruned: never the best answer at a node of any table)\n";
  PrintPieces(layout, st, s);
  s << "  nodes             " << st.total.nodes << " in " << st.enumerated << " tables (continuation "
    << st.total.by_continuation << ", " << o.solver << " " << st.total.by_solver << ", exact fallback "
    << st.total.by_fallback << ", saturated " << st.total.saturated << ")\n";
  s << "  infeasible        " << st.total.infeasible << "\n";
  s << std::defaultfloat << std::setprecision(3) << "  worst violation   " << st.total.worst_violation << " (max over stored nodes)\n";
  s << "  worst KKT resid.  " << st.total.worst_kkt_residual << "\n";
  s << "  wall time         " << std::fixed << std::setprecision(2) << st.total.wall_seconds << " s\n";
  s << "  layout sha256     " << set.layout_sha256 << "\n";
  s << "  wrote             " << output << " (combination set, format 3)";
  if (!o.cpp.empty()) s << ", " << o.cpp;
  if (!o.c_header.empty()) s << ", " << o.c_header;
  s << "\n";
  std::cout << s.str();
}

// A failure set's plan, made before any node is solved: its configurations in the order
// BuildFailureSet builds them (intact, then Layout::FailureGroups()), which of them get a table or
// combination set (the others have no authority), and with `estimate` the estimate of all their
// tables (a combination set's: each combination's).
struct FailurePlan {
  size_t configurations = 0;        // every configuration, intact first
  std::vector<size_t> built;        // indices (build order) of those with a table or set
  long tables = 0;
  long nodes = 0;
  double seconds = 0.0;
  std::uint64_t memory = 0;  // the largest table's: they are built one after the other
};

FailurePlan PlanFailureSet(const Layout& layout, const BuildOptions& options, bool estimate) {
  FailurePlan plan;
  std::vector<RedundancyGroup> groups = layout.FailureGroups();
  groups.insert(groups.begin(), RedundancyGroup{"intact", {}});
  for (const RedundancyGroup& g : groups) {
    ++plan.configurations;
    const Layout rest = RemainingLayout(layout, g.thrusters);
    if (rest.thrusters.size() < static_cast<size_t>(kMinLayoutThrusters)) continue;
    // A combination set builds one convex table per combination of pieces.
    std::vector<Layout> convex;
    if (rest.pieced()) {
      for (const std::vector<int>& c : EnumerateCombinations(rest)) convex.push_back(CombinationLayout(rest, c));
    } else {
      convex.push_back(rest);
    }
    bool authority = false;
    for (const Layout& l : convex) {
      try {
        const Table header = PlanTable(l, options);
        authority = true;
        ++plan.tables;
        plan.nodes += header.nodes();
        if (!estimate) continue;
        const BuildEstimate e = EstimateBuild(header, options, true);
        plan.seconds += e.seconds;
        plan.memory = std::max(plan.memory, e.memory.bytes);
      } catch (const InputError&) {
        // Rank < 3 without the group: no authority, BuildFailureSet builds nothing for it (the
        // intact layout's own error comes from the build itself).
      }
    }
    if (authority) plan.built.push_back(plan.configurations - 1);
  }
  return plan;
}

// A failure set: the intact table and one per redundancy group failure, in one file (format 4);
// for a pieced layout a combination set per configuration (format 5). What plain generate writes
// for a layout that names redundancy_groups, and --failure-tables for any layout.
void RunGenerateFailures(const GenerateOptions& o, const Layout& layout, const std::string& output) {
  auto progress = std::make_shared<Progress>(o.quiet);
  BuildOptions options = MakeBuildOptions(o, progress);
  PrepareForWriting(o, OutputPaths(o, layout));
  const FailurePlan plan = PlanFailureSet(layout, options, !o.quiet);
  if (!o.quiet) {
    // One estimate for the whole set, printed first: every configuration's tables.
    std::cerr << "generate: failure set of " << plan.configurations << " configurations (" << plan.built.size()
              << " with authority), " << plan.tables << (plan.tables == 1 ? " table, " : " tables, ") << plan.nodes
              << " nodes; estimated memory " << FormatBytes(plan.memory) << ", time about "
              << EstimateText(plan.seconds) << " s in total (infeasible nodes not included)\n";
    progress->SetEstimate(plan.seconds, FormatBytes(plan.memory));
  }
  // Progress says which configuration the reports that follow are about.
  options.begin_configuration = [progress](const std::string& configuration) { progress->Begin(configuration + ": "); };
  FailureBuildStats st;
  // Every message of a configuration's build names it (ConfigurationLabel).
  const FailureSet set = BuildFailureSet(layout, options, &st);
  // The headers are written beside their final names first; every file is committed only after
  // the HDF5 file is written, so a failed run replaces none of them.
  std::vector<std::unique_ptr<AtomicOutput>> headers;
  if (!o.cpp.empty()) {
    headers.push_back(std::make_unique<AtomicOutput>(o.cpp));
    headers.back()->Write(GenerateCppFailureHeader(set));
  }
  if (!o.c_header.empty()) {
    headers.push_back(std::make_unique<AtomicOutput>(o.c_header));
    headers.back()->Write(GenerateCFailureHeader(set));
  }
  for (auto& h : headers) h->Sync();
  WriteFailureSet(set, output);
  for (auto& h : headers) h->Commit();
  if (o.quiet) return;
  std::ostringstream s;
  s << "thrustlut generate: " << layout.name << " (" << layout.thrusters.size() << " thrusters, from " << layout.source
    << "): failure set, " << set.configurations.size() << " configurations"
    << (o.failure_tables ? "" : " (the layout names redundancy_groups; --no-failure-tables: the intact table alone)")
    << "\n";
  for (const FailureConfiguration& c : set.configurations) {
    s << "  " << std::left << std::setw(18) << c.name;
    if (c.authority && set.pieced()) {
      long nodes = 0;
      for (const Table& t : c.set.tables) nodes += t.nodes();
      s << c.set.thrusters() << " thrusters, " << c.set.tables.size() << " of " << c.set.enumerated
        << " combinations retained, " << nodes << " nodes" << (c.set.tables.front().is_shells() ? "" : " (box)") << "\n";
    } else if (c.authority) {
      s << c.table.thrusters() << " thrusters, " << c.table.nodes() << " nodes"
        << (c.table.layout.saturation == SaturationPolicy::kLeastSquares ? " (box, least-squares saturation)" : "")
        << "\n";
    } else {
      s << "no_authority: without it the layout loses " << c.lost << "\n";
    }
  }
  s << "  nodes             " << st.total.nodes << " (saturated " << st.total.saturated << ", infeasible "
    << st.total.infeasible << ")\n";
  s << std::defaultfloat << std::setprecision(3) << "  worst violation   " << st.total.worst_violation << "\n";
  s << "  worst KKT resid.  " << st.total.worst_kkt_residual << "\n";
  s << "  wall time         " << std::fixed << std::setprecision(2) << st.total.wall_seconds << " s\n";
  s << "  layout sha256     " << set.layout_sha256 << "\n";
  s << "  wrote             " << output << " (failure set, format " << set.format_version() << ")"
    << (o.cpp.empty() ? "" : ", " + o.cpp) << (o.c_header.empty() ? "" : ", " + o.c_header) << "\n";
  std::cout << s.str();
}

// load -> (StreamTable: resolve the grid -> estimate -> solve -> write) -> commit -> report.
void RunGenerate(const GenerateOptions& o) {
  const Layout layout = LoadLayoutWithOverrides(o);
  // Before any output is touched: with --strict a slip exits 2 and writes nothing.
  ReportUnitSlips("thrustlut generate", o.layout, o.layout, layout, o.strict, "nothing written");
  // A layout that names its redundancy groups gets its failure set (docs/capability.md#failure-tables).
  if (o.failure_tables || (!layout.redundancy_groups.empty() && !o.no_failure_tables)) {
    const std::vector<std::string> outputs = OutputPaths(o, layout);
    RequireWritableOutputs(o, outputs.front());
    RunGenerateFailures(o, layout, outputs.front());
    return;
  }
  if (layout.pieced()) {
    const std::vector<std::string> outputs = OutputPaths(o, layout);
    RequireWritableOutputs(o, outputs.front());
    RunGenerateSet(o, layout, outputs);
    return;
  }
  const std::vector<std::string> outputs = OutputPaths(o, layout);
  const std::string& output = outputs.front();
  RequireWritableOutputs(o, output);
  auto progress = std::make_shared<Progress>(o.quiet);
  const BuildOptions options = MakeBuildOptions(o, progress);
  const MemoryLimit limit = MemoryLimitOf(o);
  PrepareForWriting(o, outputs);

  TableOutputs files(o, output);
  TableStream stream;
  // The header comes with the grid resolved (automatic axes: the attainable set's bounding box).
  stream.begin = [&](const Table& header) {
    const BuildEstimate estimate = EstimateBuild(header, options, files.keep_table());
    RequireMemory(header, estimate, limit, files.keep_table());
    const std::vector<DiskUse> disk = EstimateDisk(header, outputs);
    RequireDisk(header, disk);
    PrintPlan(o, options, header, estimate, limit, disk);
    progress->SetEstimate(estimate.seconds, FormatBytes(estimate.memory.bytes));
    files.Begin(header);
  };
  stream.slice = [&files](long s, const TableSlice& slice) { files.Slice(s, slice); };
  BuildStats stats;
  StreamTable(layout, options, stream, &stats);
  files.Commit();

  WarnOfAmplification(layout, files.table(), files.amplification());
  if (!o.quiet) PrintSummary(o, layout, output, files.table(), stats, files.amplification());
}

}  // namespace

void AddGenerateCommand(CLI::App& app, Status* /*status*/) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* sub = app.add_subcommand("generate", "Solve the allocation QP at every grid node of a layout and write the table");
  sub->add_option("layout", o->layout, "Layout file (YAML, see docs/formats.md)")->required();
  sub->add_option("-o,--output", o->output, "HDF5 table to write (default: <name>.h5 in the current folder)");
  sub->add_option("--name", o->name,
                  "Table name, overriding the layout's unless that spells the same identifier: the C++ "
                  "namespace thrustlut::tables::<name> and C prefix (thrustlut_add_table passes its target name)");
  sub->add_option("--cpp", o->cpp, "Also write the table as a C++17 header");
  sub->add_option("--c-header", o->c_header, "Also write the table as a C99 header for the C API");
  sub->add_option("--solver", o->solver, "Solver for nodes continuation cannot certify")
      ->check(CLI::IsMember({"ipopt", "nlopt"}))
      ->capture_default_str();
  sub->add_option("--grid-points", o->grid_points, "Points per axis, overriding the layout's grid")
      ->check(CLI::Range(2, 1025));
  sub->add_option("--grid-kind", o->grid_kind,
                  "Grid kind, overriding the layout's: box (points per axis) or shells (face_points x "
                  "face_points directions per cube face, shells levels; docs/allocation.md#shell-tables)")
      ->check(CLI::IsMember({"box", "shells"}));
  sub->add_option("--face-points", o->face_points, "Shells: points per face coordinate, overriding the layout's")
      ->check(CLI::Range(2, 257));
  sub->add_option("--saturation", o->saturation, "Saturation policy, overriding the layout's (limited layouts)")
      ->check(CLI::IsMember({"direction", "yaw-first", "least-squares"}));
  sub->add_option("--jobs", o->jobs, "Worker processes (default: number of cores)")->check(CLI::Range(1, 256));
  sub->add_flag("--allow-infeasible", o->allow_infeasible,
                "Store infeasible nodes (status 1, least-violation c) instead of failing");
  sub->add_flag("--no-continuation", o->no_continuation, "Send every node through the solver");
  sub->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
  CLI::Option* failures = sub->add_flag(
      "--failure-tables", o->failure_tables,
      "Also one table per redundancy group failure, in the same file (a failure set, format 4; 5 for a layout with "
      "zones or wide sectors): each thruster its own group unless the layout names redundancy_groups, whose "
      "failure set plain generate writes");
  sub->add_flag("--no-failure-tables", o->no_failure_tables,
                "The intact table alone, also for a layout that names redundancy_groups")
      ->excludes(failures);
  sub->add_flag("--strict", o->strict,
                "Unit slips (a max_thrust or thrust_coefficient 100x off the other units' median, angles that "
                "look like radians, a lopsided box) are errors: exit 2, nothing written (default: warnings)");
  sub->add_option("--max-memory", o->max_memory,
                  "Refuse a grid whose estimated memory exceeds this (K, M, G, T suffixes; default: MemAvailable "
                  "of /proc/meminfo); -o alone streams box grids, --cpp/--c-header keep the whole table");
  sub->callback([o] { RunGenerate(*o); });
}

}  // namespace thrustlut::cli
