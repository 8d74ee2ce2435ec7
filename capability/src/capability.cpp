// The capability analysis (docs/capability.md#search): per configuration and heading, the largest
// wind speed whose load is attainable, by bisection on the attainability LP.
#include "thrustlut/capability/capability.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "thrustlut/attainability.hpp"
#include "thrustlut/sim/environment_loads.hpp"

namespace thrustlut::capability {
namespace {

// Scan step before bisecting, when the attainable speeds need not be one interval.
constexpr double kScanStep = 1.0;  // m/s
constexpr double kBowSector = 30.0;  // deg either side of the bow

struct Search {
  AttainabilityLp* lp;
  const CapabilityEnvironment* env;
  long solves = 0;
  // The thrusters must produce the load's opposite (thrustlut/sim/environment_loads.hpp).
  bool Attainable(double from_deg, double v) {
    ++solves;
    return lp->Attainable(sim::ThrustToBalance(env->Load(from_deg, v)));
  }
};

// The limiting speed at one heading: the largest speed proved attainable with the next one
// `resolution` above it proved not (or max_wind_speed, or 0 when not even calm is held); with the
// limiting thrusters and every thruster's utilisation at that speed's load.
double Limit(Search* s, double from_deg, bool scan, std::vector<int>* limiting, std::vector<double>* utilisation) {
  const CapabilityEnvironment& env = *s->env;
  limiting->clear();
  utilisation->clear();
  double lo = 0.0, hi = env.max_wind_speed;
  if (!s->Attainable(from_deg, 0.0)) {
    *limiting = s->lp->Limiting();
    return 0.0;
  }
  if (scan) {
    // The first unattainable speed on a 1 m/s grid brackets the first boundary crossing.
    for (double v = kScanStep; v < env.max_wind_speed; v += kScanStep) {
      if (!s->Attainable(from_deg, v)) {
        hi = v;
        break;
      }
      lo = v;
    }
  }
  if (hi == env.max_wind_speed && s->Attainable(from_deg, hi)) {
    *utilisation = s->lp->ThrustFractions();  // of that last solve, at the ceiling's load
    return hi;  // held at the ceiling: nothing limits within the search
  } else {
    while (hi - lo > env.resolution) {
      const double mid = 0.5 * (lo + hi);
      (s->Attainable(from_deg, mid) ? lo : hi) = mid;
    }
  }
  ++s->solves;
  s->lp->Utilisation(sim::ThrustToBalance(env.Load(from_deg, lo)));
  *limiting = s->lp->Limiting();
  *utilisation = s->lp->ThrustFractions();
  return lo;
}

Curve Run(const Layout& layout, const CapabilityEnvironment& env, const std::vector<double>& headings, bool scan,
          const std::string& name, const std::vector<int>& failed, long* solves) {
  AttainabilityLp lp(layout, failed, env.thrust_reserve);
  Curve c;
  c.name = name;
  c.failed = failed;
  c.rank = lp.rank();
  c.lost = lp.LostAuthority();
  Search s{&lp, &env};
  for (double h : headings) {
    std::vector<int> lim;
    std::vector<double> use;
    c.speed.push_back(Limit(&s, h, scan, &lim, &use));
    c.limiting.push_back(lim);
    c.utilisation.push_back(use);
  }
  *solves += s.solves;
  return c;
}

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

CapabilityResult Analyse(const Layout& layout, const CapabilityEnvironment& env) {
  CapabilityResult r;
  const int count = static_cast<int>(std::lround(360.0 / env.heading_step_deg));
  for (int k = 0; k < count; ++k) r.headings_deg.push_back(k * env.heading_step_deg);
  // One interval [0, V*] of attainable speeds needs a convex set and a straight load path.
  r.scanned = layout.pieced() || !env.QuadraticInSpeed();
  r.intact = Run(layout, env, r.headings_deg, r.scanned, "intact", {}, &r.lp_solves);
  for (const RedundancyGroup& g : layout.FailureGroups()) {
    r.groups.push_back(Run(layout, env, r.headings_deg, r.scanned, g.name, g.thrusters, &r.lp_solves));
  }
  for (size_t h = 0; h < r.headings_deg.size(); ++h) {
    int worst = 0;
    for (size_t g = 1; g < r.groups.size(); ++g) {
      if (r.groups[g].speed[h] < r.groups[static_cast<size_t>(worst)].speed[h]) worst = static_cast<int>(g);
    }
    r.wcsf_group.push_back(worst);
    r.wcsf.push_back(r.groups.empty() ? r.intact.speed[h] : r.groups[static_cast<size_t>(worst)].speed[h]);
  }
  return r;
}

double BowMinimum(const std::vector<double>& headings_deg, const std::vector<double>& speed) {
  double m = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < headings_deg.size(); ++k) {
    const double off = std::fabs(std::remainder(headings_deg[k], 360.0));
    if (off <= kBowSector + 1e-9) m = std::min(m, speed[k]);
  }
  return m;
}

double Minimum(const std::vector<double>& speed) {
  double m = std::numeric_limits<double>::infinity();
  for (double v : speed) m = std::min(m, v);
  return m;
}

std::string SummaryText(const CapabilityResult& r) {
  std::string worst;
  double low = std::numeric_limits<double>::infinity();
  for (size_t h = 0; h < r.wcsf.size(); ++h) {
    if (r.wcsf[h] < low && !r.groups.empty()) {
      low = r.wcsf[h];
      worst = r.groups[static_cast<size_t>(r.wcsf_group[h])].name;
    }
  }
  return "intact " + Fixed(BowMinimum(r.headings_deg, r.intact.speed), 1) + " m/s bow (+-30 deg), " +
         Fixed(Minimum(r.intact.speed), 1) + " m/s all round; WCSF " + Fixed(BowMinimum(r.headings_deg, r.wcsf), 1) +
         " / " + Fixed(Minimum(r.wcsf), 1) + " m/s (worst: without " + worst + ")";
}

std::string ToJson(const Layout& layout, const CapabilityEnvironment& env, const CapabilityResult& r) {
  using Json = nlohmann::ordered_json;
  auto names = [&layout](const std::vector<std::vector<int>>& per_heading) {
    Json out = Json::array();
    for (const std::vector<int>& ids : per_heading) {
      Json row = Json::array();
      for (int i : ids) row.push_back(layout.thrusters[static_cast<size_t>(i)].name);
      out.push_back(row);
    }
    return out;
  };
  Json j;
  j["layout"] = layout.name;
  const size_t slash = env.source.find_last_of('/');
  j["environment"] = slash == std::string::npos ? env.source : env.source.substr(slash + 1);
  j["dynamic_allowance"] = env.dynamic_allowance;
  j["thrust_reserve"] = env.thrust_reserve;
  j["resolution_m_s"] = env.resolution;
  j["max_speed_m_s"] = env.max_wind_speed;
  j["headings_deg"] = r.headings_deg;
  j["intact"] = r.intact.speed;
  Json groups = Json::object(), members = Json::object(), authority = Json::object();
  Json limiting = Json::object();
  limiting["intact"] = names(r.intact.limiting);
  for (const Curve& c : r.groups) {
    groups[c.name] = c.speed;
    Json m = Json::array();
    for (int i : c.failed) m.push_back(layout.thrusters[static_cast<size_t>(i)].name);
    members[c.name] = m;
    limiting[c.name] = names(c.limiting);
    if (c.rank < 3) authority[c.name] = c.lost;
  }
  j["groups"] = groups;
  j["wcsf"] = r.wcsf;
  Json wg = Json::array();
  std::vector<std::vector<int>> wl;
  for (size_t h = 0; h < r.wcsf.size(); ++h) {
    const Curve& c = r.groups[static_cast<size_t>(r.wcsf_group[h])];
    wg.push_back(c.name);
    wl.push_back(c.limiting[h]);
  }
  j["wcsf_group"] = wg;
  limiting["wcsf"] = names(wl);
  j["limiting_thrusters"] = limiting;
  // Per configuration, per heading: each working thruster's name -> its utilisation (null where not
  // even calm is held).
  auto use = [&layout](const Curve& c) {
    Json out = Json::array();
    for (const std::vector<double>& u : c.utilisation) {
      Json row = Json::object();
      for (size_t i = 0; i < layout.thrusters.size(); ++i) {
        if (std::find(c.failed.begin(), c.failed.end(), static_cast<int>(i)) != c.failed.end()) continue;
        row[layout.thrusters[i].name] = u.empty() ? Json(nullptr) : Json(u[i]);
      }
      out.push_back(row);
    }
    return out;
  };
  Json utilisation = Json::object();
  utilisation["intact"] = use(r.intact);
  for (const Curve& c : r.groups) utilisation[c.name] = use(c);
  j["utilisation"] = utilisation;
  j["group_members"] = members;
  j["no_authority"] = authority;
  Json s;
  s["intact_bow_min_m_s"] = BowMinimum(r.headings_deg, r.intact.speed);
  s["intact_min_m_s"] = Minimum(r.intact.speed);
  s["wcsf_bow_min_m_s"] = BowMinimum(r.headings_deg, r.wcsf);
  s["wcsf_min_m_s"] = Minimum(r.wcsf);
  s["text"] = SummaryText(r);
  j["summary"] = s;
  j["search"] = {{"lp_solves", r.lp_solves}, {"scanned", r.scanned}};
  return j.dump(2) + "\n";
}

std::string ToCsv(const Layout& layout, const CapabilityResult& r) {
  std::ostringstream csv;
  csv << "heading_deg,intact";
  for (const Curve& c : r.groups) csv << ",without_" << c.name;
  csv << ",wcsf,wcsf_group,intact_limiting,wcsf_limiting";
  // Then per thruster its utilisation intact and in the WCSF configuration (empty where it failed
  // or not even calm is held).
  for (const Thruster& t : layout.thrusters) csv << ",intact_utilisation_" << t.name;
  for (const Thruster& t : layout.thrusters) csv << ",wcsf_utilisation_" << t.name;
  csv << "\n";
  auto use = [&layout](const Curve& c, size_t h) {
    std::string s;
    for (size_t i = 0; i < layout.thrusters.size(); ++i) {
      const bool failed = std::find(c.failed.begin(), c.failed.end(), static_cast<int>(i)) != c.failed.end();
      s += "," + (failed || c.utilisation[h].empty() ? std::string() : Fixed(c.utilisation[h][i], 4));
    }
    return s;
  };
  auto joined = [&layout](const std::vector<int>& ids) {
    std::string s;
    for (int i : ids) s += (s.empty() ? "" : " ") + layout.thrusters[static_cast<size_t>(i)].name;
    return s;
  };
  for (size_t h = 0; h < r.headings_deg.size(); ++h) {
    csv << Fixed(r.headings_deg[h], 1) << "," << Fixed(r.intact.speed[h], 3);
    for (const Curve& c : r.groups) csv << "," << Fixed(c.speed[h], 3);
    const Curve& w = r.groups[static_cast<size_t>(r.wcsf_group[h])];
    csv << "," << Fixed(r.wcsf[h], 3) << "," << w.name << "," << joined(r.intact.limiting[h]) << ","
        << joined(w.limiting[h]) << use(r.intact, h) << use(w, h) << "\n";
  }
  return csv.str();
}

}  // namespace thrustlut::capability
