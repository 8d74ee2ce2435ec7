// Fuzz target: bytes -> a TableData with arbitrary declared sizes, buffer lengths and contents ->
// TableView::Create, and when the view accepts, Allocate / AllocatePinv at demands including NaN,
// infinities, huge and subnormal values.
//
// Each buffer is allocated with exactly the length the TableData states (new T[length], so ASan
// reports any read past it, even of a zero-length buffer); the declared sizes (thrusters,
// size_x/y/n, face_points, shell_count) may disagree with those lengths. The view must refuse such
// data and never read out of bounds. On an accepted view every call must return finite commands
// within the sectors and a finite produced force, or the status kInvalid.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <vector>

#include "thrustlut/allocator.hpp"

namespace {

using thrustlut::TableData;

constexpr std::size_t kMaxElements = 1 << 16;  // keeps one input's buffers below 1 MB
constexpr double kPi = 3.14159265358979323846;

// The choices below are arranged so that an exhausted provider (which returns 0, false or the
// range's lower end) yields a valid table: the fuzzer then reaches Allocate from short inputs,
// and spends its bytes on breaking one rule at a time.

// A size the fuzzer controls: mostly in [lo, hi] (lo valid), sometimes any int.
int Size(FuzzedDataProvider& p, int lo, int hi) {
  return p.ConsumeBool() ? p.ConsumeIntegral<int>() : p.ConsumeIntegralInRange<int>(lo, hi);
}

// True with probability 1 / (n + 1), false when the provider is exhausted.
bool Rarely(FuzzedDataProvider& p, int n) { return p.ConsumeIntegralInRange<int>(0, n) == n; }

double Special(FuzzedDataProvider& p) {
  constexpr double kValues[] = {0.0, -0.0, 1.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
                                1e-300, 1e300, kPi / 2, -kPi / 2};
  return kValues[p.ConsumeIntegralInRange<std::size_t>(0, sizeof kValues / sizeof kValues[0] - 1)];
}

double Raw(FuzzedDataProvider& p) {
  switch (p.ConsumeIntegralInRange<int>(0, 2)) {
    case 0: return Special(p);
    case 1: return p.ConsumeFloatingPoint<double>();
    default: return p.ConsumeFloatingPointInRange<double>(-10.0, 10.0);
  }
}

enum class Shape { kAxis, kFace, kShells, kPositive, kSigned, kAngle, kSwing, kLimit, kIdle };

// One element shaped so that valid tables are common, unless the fuzzer picks a raw value.
double Value(FuzzedDataProvider& p, Shape shape, std::size_t i, std::size_t n, double step, std::size_t zero) {
  if (Rarely(p, 15)) return Raw(p);
  const double u = p.ConsumeProbability<double>();
  switch (shape) {
    case Shape::kAxis: return (static_cast<double>(i) - static_cast<double>(zero) - 0.5) * step;  // 0 inside
    case Shape::kFace: return n < 2 ? -1.0 : (i + 1 == n ? 1.0 : -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(n - 1));
    case Shape::kShells: return static_cast<double>(i + 1) * step;
    case Shape::kPositive: return 0.01 + 100.0 * u;
    case Shape::kSigned: return (2.0 * u - 1.0) * step;
    case Shape::kAngle: return (2.0 * u - 1.0) * kPi;
    case Shape::kSwing: return kPi / 2 * (0.001 + 0.999 * u);
    case Shape::kLimit: return u < 0.3 ? std::numeric_limits<double>::infinity() : 0.01 + 10.0 * u;
    case Shape::kIdle: return 0.05 * u;
  }
  return 0.0;
}

// A buffer of exactly `length` elements; `length` comes from the sizes the TableData declares
// (implied), sometimes off by a little or arbitrary, so that sizes and lengths disagree.
template <typename T>
struct Buffer {
  std::unique_ptr<T[]> data;
  std::size_t length = 0;
  bool null = false;
};

std::size_t Length(FuzzedDataProvider& p, long long implied) {
  const bool fits = implied >= 0 && implied <= static_cast<long long>(kMaxElements);
  switch (p.ConsumeIntegralInRange<int>(0, 7)) {
    case 7: {
      const long long off = implied + p.ConsumeIntegralInRange<int>(-2, 2);
      return off >= 0 && off <= static_cast<long long>(kMaxElements) ? static_cast<std::size_t>(off) : 0;
    }
    case 6: return p.ConsumeIntegralInRange<std::size_t>(0, 64);
    default: return fits ? static_cast<std::size_t>(implied) : p.ConsumeIntegralInRange<std::size_t>(0, 64);
  }
}

Buffer<double> Doubles(FuzzedDataProvider& p, long long implied, Shape shape, bool optional) {
  Buffer<double> b;
  if (Rarely(p, optional ? 3 : 31)) {
    b.null = true;
    b.length = p.ConsumeBool() ? 0 : p.ConsumeIntegralInRange<std::size_t>(1, 8);  // a null with a length must be refused
    return b;
  }
  b.length = Length(p, implied);
  b.data.reset(new double[b.length]);
  const double step = shape == Shape::kSigned ? (p.ConsumeBool() ? 1.0 : 1e3 * p.ConsumeProbability<double>())
                                              : 0.01 + 10.0 * p.ConsumeProbability<double>();
  const std::size_t zero = b.length < 2 ? 0 : p.ConsumeIntegralInRange<std::size_t>(0, b.length - 2);
  for (std::size_t i = 0; i < b.length; ++i) b.data[i] = Value(p, shape, i, b.length, step, zero);
  return b;
}

Buffer<std::int8_t> Status(FuzzedDataProvider& p, long long implied) {
  Buffer<std::int8_t> b;
  if (p.ConsumeBool()) {
    b.null = true;
    b.length = Rarely(p, 7) ? 1 : 0;
    return b;
  }
  b.length = Length(p, implied);
  b.data.reset(new std::int8_t[b.length]);
  for (std::size_t i = 0; i < b.length; ++i) {
    b.data[i] = Rarely(p, 7) ? p.ConsumeIntegral<std::int8_t>() : std::int8_t{0};
  }
  return b;
}

template <typename T>
void Set(const Buffer<T>& b, const T** ptr, std::size_t* length) {
  *ptr = b.null ? nullptr : b.data.get();
  *length = b.length;
}

long long Product(std::initializer_list<long long> factors) {
  long long r = 1;
  for (long long f : factors) {
    if (f < 0 || (f != 0 && r > static_cast<long long>(kMaxElements) / f)) return -1;
    r *= f;
  }
  return r;
}

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_table_view: %s\n", what);
    std::abort();
  }
}

void CheckCommands(const thrustlut::TableView& view, thrustlut::AllocStatus status, const double tau[3],
                   const thrustlut::ThrusterCommand* cmd, const double* produced, bool sector) {
  const bool finite_tau = std::isfinite(tau[0]) && std::isfinite(tau[1]) && std::isfinite(tau[2]);
  if (!finite_tau) Check(status == thrustlut::AllocStatus::kInvalid, "NaN or infinite tau not reported invalid");
  const TableData& d = view.data();
  for (int i = 0; i < view.thrusters(); ++i) {
    const thrustlut::ThrusterCommand& c = cmd[i];
    if (status == thrustlut::AllocStatus::kInvalid) {
      Check(c.thrust == 0.0 && c.tx == 0.0 && c.ty == 0.0 && c.speed == 0.0 && c.held, "invalid: thrust not zeroed");
    }
    Check(std::isfinite(c.tx) && std::isfinite(c.ty) && std::isfinite(c.thrust) && std::isfinite(c.theta) &&
              std::isfinite(c.azimuth) && std::isfinite(c.speed),
          "non-finite command without status invalid");
    Check(c.thrust >= 0.0 && c.speed >= 0.0, "negative thrust or speed");
    Check(c.azimuth > -kPi && c.azimuth <= kPi, "azimuth outside (-pi, pi]");
    if (sector) Check(std::fabs(c.theta) <= d.max_swing[i], "swing angle outside the sector");
  }
  if (produced != nullptr) {
    Check(std::isfinite(produced[0]) && std::isfinite(produced[1]) && std::isfinite(produced[2]),
          "non-finite produced force without status invalid");
  }
}

// THRUSTLUT_FUZZ_PRINT=1 prints the decoded table and demands, to turn a crash into a unit test.
void Print(const TableData& d, const char* what) {
  if (std::getenv("THRUSTLUT_FUZZ_PRINT") == nullptr) return;
  std::fprintf(stderr, "%s: thrusters %d kind %d saturation %d sizes %d %d %d face %d shells %d\n", what, d.thrusters,
               d.grid_kind, d.saturation, d.size_x, d.size_y, d.size_n, d.face_points, d.shell_count);
  auto row = [](const char* name, const double* v, std::size_t n) {
    std::fprintf(stderr, "  %s [%zu]%s", name, n, v == nullptr ? " null" : "");
    for (std::size_t i = 0; v != nullptr && i < n && i < 12; ++i) std::fprintf(stderr, " %a", v[i]);
    std::fprintf(stderr, "\n");
  };
  row("axis_x", d.axis_x, d.axis_x_length);
  row("axis_y", d.axis_y, d.axis_y_length);
  row("axis_n", d.axis_n, d.axis_n_length);
  row("face_axis", d.face_axis, d.face_axis_length);
  row("shells", d.shells, d.shells_length);
  row("scale", d.scale, d.scale_length);
  row("T", d.T, d.T_length);
  row("A", d.A, d.A_length);
  row("P", d.P, d.P_length);
  row("mount_angle", d.mount_angle, d.mount_angle_length);
  row("max_swing", d.max_swing, d.max_swing_length);
  row("thrust_coefficient", d.thrust_coefficient, d.thrust_coefficient_length);
  row("max_thrust", d.max_thrust, d.max_thrust_length);
  row("idle_thrust", d.idle_thrust, d.idle_thrust_length);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  FuzzedDataProvider p(bytes, size);
  TableData d;
  d.thrusters = Size(p, 2, 17);
  d.grid_kind = Rarely(p, 15) ? p.ConsumeIntegral<std::int8_t>() : static_cast<std::int8_t>(p.ConsumeBool() ? 1 : 0);
  d.saturation = Rarely(p, 15) ? p.ConsumeIntegral<std::int8_t>() : static_cast<std::int8_t>(p.ConsumeBool() ? 1 : 0);
  d.size_x = Size(p, 2, 6);
  d.size_y = Size(p, 2, 6);
  d.size_n = Size(p, 2, 6);
  d.face_points = Size(p, 2, 6);
  d.shell_count = Size(p, 1, 4);
  const long long n = d.thrusters;
  const bool shells = d.grid_kind == 1;
  const long long nodes = shells ? Product({6, d.face_points, d.face_points, d.shell_count})
                                 : Product({d.size_x, d.size_y, d.size_n});
  const Buffer<double> ax = Doubles(p, d.size_x, Shape::kAxis, false);
  const Buffer<double> ay = Doubles(p, d.size_y, Shape::kAxis, false);
  const Buffer<double> an = Doubles(p, d.size_n, Shape::kAxis, false);
  const Buffer<double> face = Doubles(p, d.face_points, Shape::kFace, false);
  const Buffer<double> levels = Doubles(p, d.shell_count, Shape::kShells, false);
  const Buffer<double> scale = Doubles(p, 3, Shape::kPositive, false);
  const Buffer<double> T = Doubles(p, Product({nodes, 2, n}), Shape::kSigned, false);
  const Buffer<std::int8_t> status = Status(p, nodes);
  const Buffer<double> A = Doubles(p, Product({3, 2, n}), Shape::kSigned, false);
  const Buffer<double> P = Doubles(p, Product({2, n, 3}), Shape::kSigned, false);
  const Buffer<double> mount = Doubles(p, n, Shape::kAngle, false);
  const Buffer<double> swing = Doubles(p, n, Shape::kSwing, false);
  const Buffer<double> k = Doubles(p, n, Shape::kPositive, false);
  const Buffer<double> limit = Doubles(p, n, Shape::kLimit, true);
  const Buffer<double> idle = Doubles(p, n, Shape::kIdle, true);
  Set(ax, &d.axis_x, &d.axis_x_length);
  Set(ay, &d.axis_y, &d.axis_y_length);
  Set(an, &d.axis_n, &d.axis_n_length);
  Set(face, &d.face_axis, &d.face_axis_length);
  Set(levels, &d.shells, &d.shells_length);
  Set(scale, &d.scale, &d.scale_length);
  Set(T, &d.T, &d.T_length);
  Set(status, &d.status, &d.status_length);
  Set(A, &d.A, &d.A_length);
  Set(P, &d.P, &d.P_length);
  Set(mount, &d.mount_angle, &d.mount_angle_length);
  Set(swing, &d.max_swing, &d.max_swing_length);
  Set(k, &d.thrust_coefficient, &d.thrust_coefficient_length);
  Set(limit, &d.max_thrust, &d.max_thrust_length);
  Set(idle, &d.idle_thrust, &d.idle_thrust_length);

  Print(d, "table");
  thrustlut::TableCheck check;
  const thrustlut::TableView view = thrustlut::TableView::Create(d, &check);
  Check(view.valid() == check.ok(), "valid() disagrees with the check");
  Check(*thrustlut::ToString(check.error) != '\0' && check.field != nullptr, "check without a rule or field");
  if (!view.valid()) return 0;
  Check(view.nodes() == nodes, "node count differs from the sizes");

  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  const double kHuge = std::numeric_limits<double>::max();
  const double kTiny = std::numeric_limits<double>::denorm_min();
  std::vector<std::vector<double>> taus = {{0.0, 0.0, 0.0},   {kNaN, 0.0, 0.0},  {0.0, kInf, 0.0},
                                           {0.0, 0.0, -kInf}, {kHuge, -kHuge, kHuge}, {kTiny, -kTiny, 2.2e-308},
                                           {-0.0, 1e-300, -1e300}};
  while (p.remaining_bytes() > 0 && taus.size() < 16) taus.push_back({Raw(p), Raw(p), Raw(p)});
  // Two allocators: a pseudoinverse call may leave a held angle outside the sector, which a table
  // call on the same allocator would then report for an idle thruster.
  thrustlut::Allocator allocator(view);
  thrustlut::Allocator pinv(view);
  thrustlut::ThrusterCommand cmd[thrustlut::kMaxThrusters];
  for (const std::vector<double>& tau : taus) {
    if (std::getenv("THRUSTLUT_FUZZ_PRINT") != nullptr) std::fprintf(stderr, "tau %a %a %a\n", tau[0], tau[1], tau[2]);
    double produced[3];
    const thrustlut::AllocStatus s = allocator.Allocate(tau.data(), cmd, produced);
    Check(*thrustlut::ToString(s) != 'u', "unknown status");
    CheckCommands(view, s, tau.data(), cmd, produced, /*sector=*/true);
    const thrustlut::AllocStatus sp = pinv.AllocatePinv(tau.data(), cmd);
    CheckCommands(view, sp, tau.data(), cmd, nullptr, /*sector=*/false);
  }
  return 0;
}
