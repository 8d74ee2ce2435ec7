#include "thrustlut/table.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "thrustlut/version.hpp"

namespace thrustlut {
namespace {

void AppendU32(std::string* out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((v >> (8 * b)) & 0xffu));
}

void AppendF64(std::string* out, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  for (int b = 0; b < 8; ++b) out->push_back(static_cast<char>((bits >> (8 * b)) & 0xffu));
}

}  // namespace

const char* Version() { return kVersionString; }

static std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("OpenSSL SHA-256 failed");
  }
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex.push_back(kHex[digest[i] >> 4]);
    hex.push_back(kHex[digest[i] & 0xf]);
  }
  return hex;
}

// Canonical layout bytes (docs/formats.md), all little-endian: the domain string
// "thrustlut-layout-v<version>\0", u32 n, then per thruster u32 byte length + UTF-8 name and x, y,
// mount_angle, max_swing, thrust_coefficient as f64. Version 2 adds max_thrust (+inf when
// unlimited) and idle_thrust per thruster, then u32 polygon_chords and u32 saturation policy code.
static std::string CanonicalLayoutHash(const Layout& layout, int version) {
  std::string bytes(version == 1 ? "thrustlut-layout-v1" : "thrustlut-layout-v2", 19);
  bytes.push_back('\0');
  AppendU32(&bytes, static_cast<std::uint32_t>(layout.thrusters.size()));
  for (const Thruster& t : layout.thrusters) {
    AppendU32(&bytes, static_cast<std::uint32_t>(t.name.size()));
    bytes += t.name;
    for (double v : {t.x, t.y, t.mount_angle, t.max_swing, t.thrust_coefficient}) AppendF64(&bytes, v);
    if (version == 2) {
      AppendF64(&bytes, t.max_thrust);
      AppendF64(&bytes, t.idle_thrust);
    }
  }
  if (version == 2) {
    AppendU32(&bytes, static_cast<std::uint32_t>(layout.polygon_chords));
    AppendU32(&bytes, static_cast<std::uint32_t>(layout.saturation));
    // The least-squares policy's weights follow its code (older policies keep their hashes).
    if (layout.saturation == SaturationPolicy::kLeastSquares) {
      for (double w : layout.saturation_weights) AppendF64(&bytes, w);
    }
    // Objectives (issue 12) extend the serialisation only when used, so that every quadratic,
    // unweighted layout keeps the hash it had: a tag, the kind, the level, the given pattern
    // (count, values), then the weights when any is not 1, then the swing weights when any is not 1.
    if (!layout.objective.is_default() || layout.weighted()) {
      bytes += std::string("objective", 9);
      bytes.push_back('\0');
      AppendU32(&bytes, static_cast<std::uint32_t>(layout.objective.kind));
      AppendF64(&bytes, layout.objective.bias);
      AppendU32(&bytes, static_cast<std::uint32_t>(layout.objective.pattern.size()));
      for (double v : layout.objective.pattern) AppendF64(&bytes, v);
      AppendU32(&bytes, layout.weighted() ? 1u : 0u);
      if (layout.weighted()) {
        for (const Thruster& t : layout.thrusters) AppendF64(&bytes, t.weight);
      }
      if (layout.swing_weighted()) {
        bytes += std::string("swing_weight", 12);
        bytes.push_back('\0');
        for (const Thruster& t : layout.thrusters) AppendF64(&bytes, t.swing_weight);
      }
    }
    // Thruster types (issue 20) only when some thruster is not an azimuth, so that every layout of
    // azimuths keeps its hash: a tag, then per thruster u32 type, f64 max_reverse_thrust and f64
    // reverse_efficiency (0 and 1 for the types other than tunnel).
    if (layout.typed()) {
      bytes += std::string("types", 5);
      bytes.push_back('\0');
      for (const Thruster& t : layout.thrusters) {
        AppendU32(&bytes, static_cast<std::uint32_t>(t.type));
        AppendF64(&bytes, t.max_reverse_thrust);
        AppendF64(&bytes, t.reverse_efficiency);
      }
    }
    // Forbidden zones (issue 20) only when some thruster has one: a tag, then per thruster u32
    // count and the zones' f64 from, to (rad). A wide sector is in max_swing already.
    bool zoned = false;
    for (const Thruster& t : layout.thrusters) zoned = zoned || !t.forbidden_zones.empty();
    if (zoned) {
      bytes += std::string("zones", 5);
      bytes.push_back('\0');
      for (const Thruster& t : layout.thrusters) {
        AppendU32(&bytes, static_cast<std::uint32_t>(t.forbidden_zones.size()));
        for (const ForbiddenZone& z : t.forbidden_zones) {
          AppendF64(&bytes, z.from);
          AppendF64(&bytes, z.to);
        }
      }
    }
  }
  return Sha256Hex(bytes);
}

std::string LayoutSha256(const Layout& layout) { return CanonicalLayoutHash(layout, 2); }

std::string LayoutSha256V1(const Layout& layout) { return CanonicalLayoutHash(layout, 1); }

Eigen::Vector3d Table::FaceDirection(int face, int i, int j) const {
  const int a = face / 2;
  const int first = a == 0 ? 1 : 0;
  const int second = a == 2 ? 1 : 2;
  Eigen::Vector3d p;
  p(a) = face % 2 == 0 ? 1.0 : -1.0;
  p(first) = face_axis[static_cast<size_t>(i)];
  p(second) = face_axis[static_cast<size_t>(j)];
  return p;
}

void TableSlice::Resize(long nodes, int thrusters) {
  const size_t k = static_cast<size_t>(nodes);
  T.resize(k * 2 * static_cast<size_t>(thrusters));
  status.resize(k);
  path.resize(k);
  iterations.resize(k);
  objective.resize(k);
  max_violation.resize(k);
  kkt_residual.resize(k);
  scale.resize(k);
  target.resize(k * 3);
}

namespace {

// Copies `count` elements at `from` of every per-node array of `src` to `to` of `dst` (a Table or
// a TableSlice); `w2` = 2n doubles of T per node.
template <typename Src, typename Dst>
void CopyNodes(const Src& src, size_t from, Dst* dst, size_t to, size_t count, size_t w2) {
  auto copy = [&](const auto& a, auto& b, size_t width) {
    std::copy(a.begin() + static_cast<std::ptrdiff_t>(from * width),
              a.begin() + static_cast<std::ptrdiff_t>((from + count) * width),
              b.begin() + static_cast<std::ptrdiff_t>(to * width));
  };
  copy(src.T, dst->T, w2);
  copy(src.status, dst->status, 1);
  copy(src.path, dst->path, 1);
  copy(src.iterations, dst->iterations, 1);
  copy(src.objective, dst->objective, 1);
  copy(src.max_violation, dst->max_violation, 1);
  copy(src.kkt_residual, dst->kkt_residual, 1);
  copy(src.scale, dst->scale, 1);
  copy(src.target, dst->target, 3);
}

}  // namespace

void Table::CopySlice(long s, TableSlice* out) const {
  const long per = slice_nodes();
  out->Resize(per, thrusters());
  CopyNodes(*this, static_cast<size_t>(s * per), out, 0, static_cast<size_t>(per), 2 * static_cast<size_t>(thrusters()));
}

void Table::StoreSlice(long s, const TableSlice& slice) {
  const size_t count = static_cast<size_t>(nodes());
  if (T.size() != count * 2 * static_cast<size_t>(thrusters())) {
    T.resize(count * 2 * static_cast<size_t>(thrusters()));
    status.resize(count);
    path.resize(count);
    iterations.resize(count);
    objective.resize(count);
    max_violation.resize(count);
    kkt_residual.resize(count);
    scale.resize(count);
    target.resize(count * 3);
  }
  const long per = slice_nodes();
  CopyNodes(slice, 0, this, static_cast<size_t>(s * per), static_cast<size_t>(per), 2 * static_cast<size_t>(thrusters()));
}

Eigen::Vector3d Table::TauAt(long k) const {
  if (is_shells()) {
    const long K = static_cast<long>(shells.size());
    const long m = static_cast<long>(face_axis.size());
    const long shell = k % K;
    const long j = (k / K) % m;
    const long i = (k / (K * m)) % m;
    const long face = k / (K * m * m);
    const Eigen::Vector3d p = FaceDirection(static_cast<int>(face), static_cast<int>(i), static_cast<int>(j));
    double s = shells[static_cast<size_t>(shell)];
    if (is_bias_shells() && s > 1.0) s = 1.0;  // kappa > 1: |tau|_c = 1, the bias falls instead
    // Capacity shells: rho_k times the direction's capacity (its cube norm on the boundary).
    if (is_capacity_shells()) s *= capacity[static_cast<size_t>(k / K)];
    return {s * scale_axes[0] * p(0), s * scale_axes[1] * p(1), s * scale_axes[2] * p(2)};
  }
  const long ny = static_cast<long>(axis_y.size());
  const long nn = static_cast<long>(axis_n.size());
  return {axis_x[static_cast<size_t>(k / (ny * nn))], axis_y[static_cast<size_t>((k / nn) % ny)],
          axis_n[static_cast<size_t>(k % nn)]};
}

void Table::SyncThrusterArrays() {
  mount_angle.clear();
  max_swing.clear();
  thrust_coefficient.clear();
  max_thrust.clear();
  idle_thrust.clear();
  weight.clear();
  swing_weight.clear();
  type.clear();
  max_reverse_thrust.clear();
  reverse_efficiency.clear();
  for (const Thruster& t : layout.thrusters) {
    if (layout.typed()) {
      type.push_back(static_cast<std::int8_t>(t.type));
      max_reverse_thrust.push_back(t.max_reverse_thrust);
      reverse_efficiency.push_back(t.reverse_efficiency);
    }
    mount_angle.push_back(t.mount_angle);
    max_swing.push_back(t.max_swing);
    thrust_coefficient.push_back(t.thrust_coefficient);
    max_thrust.push_back(t.max_thrust);
    idle_thrust.push_back(t.idle_thrust);
    weight.push_back(t.weight);
    swing_weight.push_back(t.swing_weight);
  }
}

double Table::BiasAt(long k) const {
  if (layout.objective.kind != ObjectiveKind::kBiased) return 0.0;
  if (!is_bias_shells()) return layout.objective.bias;
  const double kappa = shells[static_cast<size_t>(k % static_cast<long>(shells.size()))];
  return kappa <= 1.0 ? bias_reference : (2.0 - kappa) * bias_reference;
}

void Table::SyncCoefficients() {
  const int m = null_dim();
  const int w = 2 * thrusters();
  const long count = nodes();
  c.assign(static_cast<size_t>(count) * m, 0.0);
  const std::vector<double> component_weights = layout.component_weights();
  const Eigen::Map<const Eigen::VectorXd> weights(component_weights.data(), w);
  const bool biased = !bias_pattern.empty();
  const Eigen::Map<const Eigen::VectorXd> pattern(biased ? bias_pattern.data() : T.data(), biased ? w : 0);
  for (long k = 0; k < count; ++k) {
    const Eigen::Map<const Eigen::VectorXd> t(T.data() + k * w, w);
    if (biased || layout.weighted()) {
      Eigen::VectorXd shifted = t;
      if (biased) shifted -= BiasAt(k) * pattern;
      Eigen::Map<Eigen::VectorXd>(c.data() + k * m, m) = V2.transpose() * (weights.asDiagonal() * shifted);
    } else {
      Eigen::Map<Eigen::VectorXd>(c.data() + k * m, m) = V2.transpose() * t;
    }
  }
}

TableData Table::Data() const {
  TableData d;
  d.thrusters = thrusters();
  if (is_shells()) {
    d.grid_kind = is_bias_shells() ? 2 : (is_capacity_shells() ? 3 : 1);
    if (is_capacity_shells()) {
      d.capacity = capacity.data();
      d.capacity_length = capacity.size();
    }
    d.bias_reference = bias_reference;
    d.bias_level = is_bias_shells() ? layout.objective.bias : 0.0;
    d.face_points = static_cast<int>(face_axis.size());
    d.face_axis = face_axis.data();
    d.face_axis_length = face_axis.size();
    d.shell_count = static_cast<int>(shells.size());
    d.shells = shells.data();
    d.shells_length = shells.size();
    d.scale = scale_axes;
    d.scale_length = 3;
  }
  d.size_x = static_cast<int>(axis_x.size());
  d.size_y = static_cast<int>(axis_y.size());
  d.size_n = static_cast<int>(axis_n.size());
  d.axis_x = axis_x.data();
  d.axis_x_length = axis_x.size();
  d.axis_y = axis_y.data();
  d.axis_y_length = axis_y.size();
  d.axis_n = axis_n.data();
  d.axis_n_length = axis_n.size();
  d.T = T.data();
  d.T_length = T.size();
  d.status = status.empty() ? nullptr : status.data();
  d.status_length = status.size();
  d.A = A.data();
  d.A_length = static_cast<std::size_t>(A.size());
  d.P = P.data();
  d.P_length = static_cast<std::size_t>(P.size());
  d.mount_angle = mount_angle.data();
  d.mount_angle_length = mount_angle.size();
  d.max_swing = max_swing.data();
  d.max_swing_length = max_swing.size();
  d.thrust_coefficient = thrust_coefficient.data();
  d.thrust_coefficient_length = thrust_coefficient.size();
  d.max_thrust = max_thrust.data();
  d.max_thrust_length = max_thrust.size();
  d.idle_thrust = idle_thrust.data();
  d.idle_thrust_length = idle_thrust.size();
  if (!type.empty()) {
    d.type = type.data();
    d.type_length = type.size();
    d.max_reverse_thrust = max_reverse_thrust.data();
    d.max_reverse_thrust_length = max_reverse_thrust.size();
    d.reverse_efficiency = reverse_efficiency.data();
    d.reverse_efficiency_length = reverse_efficiency.size();
  }
  d.saturation = static_cast<std::int8_t>(layout.saturation);
  return d;
}

}  // namespace thrustlut
