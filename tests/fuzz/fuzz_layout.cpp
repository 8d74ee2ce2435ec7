// Fuzz target: YAML text -> the layout parser and validator (thrustlut::ParseLayout).
// Any input may be refused with an InputError (file:line: field = value: rule); nothing else may
// escape, crash, leak or trip a sanitizer. A layout the parser accepts must pass ValidateLayout
// again unchanged and give its hash and C++ identifier.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "thrustlut/layout.hpp"
#include "thrustlut/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  thrustlut::Layout layout;
  try {
    layout = thrustlut::ParseLayout(text, "fuzz.yaml");
  } catch (const thrustlut::InputError&) {
    return 0;  // refused with a message: the expected outcome for most inputs
  }
  // Accepted: the same rules hold when checked again (no InputError may escape from here).
  thrustlut::ValidateLayout(layout);
  (void)thrustlut::LayoutSha256(layout);
  (void)thrustlut::CppIdentifier(layout.name);
  // What the generator and the runtime rely on: a box axis of an accepted layout has finite,
  // strictly increasing node values from exactly min to exactly max (TableView refuses anything else).
  for (const thrustlut::GridAxis* axis : {&layout.grid.X, &layout.grid.Y, &layout.grid.N}) {
    if (axis->automatic || layout.grid.kind != thrustlut::GridKind::kBox) continue;
    const std::vector<double> v = axis->Values();
    if (v.size() != static_cast<std::size_t>(axis->points) || v.front() != axis->min || v.back() != axis->max) std::abort();
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i]) || (i > 0 && !(v[i] > v[i - 1]))) std::abort();
    }
  }
  if (layout.grid.kind == thrustlut::GridKind::kShells) {
    const std::vector<double> f = layout.grid.FaceValues();
    if (f.size() != static_cast<std::size_t>(layout.grid.face_points) || f.front() != -1.0 || f.back() != 1.0) std::abort();
    for (std::size_t i = 1; i < f.size(); ++i) {
      if (!(f[i] > f[i - 1])) std::abort();
    }
    for (int a = 0; a < 3; ++a) {
      const double s = layout.grid.Scale(a);
      if (!(s > 0.0 && std::isfinite(s))) std::abort();
    }
  }
  return 0;
}
