#include "study_tables.hpp"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "cdpr/io/atomic_file.hpp"
#include "cdpr/io/controller_json.hpp"
#include "cdpr/io/sim_output.hpp"
#include "cdpr/sim/simulation.hpp"
#include "study_claims.hpp"
#include "study_preflight.hpp"

namespace cdpr::study {
namespace {

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6e", v);
  return buf;
}

std::string fmt_short(double v) {
  if (!std::isfinite(v)) return fmt(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// A parameter value as one CSV field: strings bare, numbers %.9g, arrays [a;b;c].
std::string param_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v.get<double>());
    return buf;
  }
  if (v.is_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ";" : "") + param_text(v[i]);
    return s + "]";
  }
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  std::string s = v.dump();
  for (char& c : s)
    if (c == ',') c = ';';
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

const char* kDofs[6] = {"x_m", "y_m", "z_m", "theta_x_deg", "theta_y_deg", "theta_z_deg"};
const char* kDofNames[6] = {"x", "y", "z", "θx", "θy", "θz"};

double metric(const nlohmann::json& rec, const std::string& group, const std::string& key) {
  if (!rec.contains("metrics")) return NAN;
  const auto& m = rec["metrics"];
  // JSON has no inf or NaN: the journal holds them as null.
  const auto num = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; };
  if (group.empty()) return m.contains(key) ? num(m[key]) : NAN;
  if (!m.contains(group) || !m[group].contains(key)) return NAN;
  return num(m[group][key]);
}

// The stability class of a finished run (docs/MODEL.md §Stability); a record without one (a
// failed run) gives its status.
std::string stability_of(const nlohmann::json& rec) {
  if (rec.contains("metrics") && rec["metrics"].contains("stability"))
    return rec["metrics"]["stability"].value("class", std::string("?"));
  return rec.value("status", std::string("failed"));
}

// The controller's label (controller_label: the type, "+joint_loop" for a workspace law as the
// cascade's outer loop, docs/MODEL.md §Controllers beyond the paper), from the run's controller
// object as the scenario reader sees it (which also allows its "model").
std::string controller_of(const Spec& spec, const Run& r) {
  static const nlohmann::json kNone = nlohmann::json::object();
  const nlohmann::json& c = r.scenario.contains("controller") ? r.scenario["controller"] : kNone;
  return controller_label(
      controller_config_from_json(JsonView(c, spec.file, "controller"), {"model"}));
}

// The other axes' values: the group a run belongs to in the summaries. The axes of the label's
// options (controller.type, controller.joint_loop) are in the controller column instead.
std::string group_of(const Run& r) {
  const std::string prefix = "controller.";
  std::string g;
  for (const auto& [k, v] : r.params) {
    const ControllerOption* o = k.compare(0, prefix.size(), prefix) == 0
                                    ? find_controller_option(k.substr(prefix.size()))
                                    : nullptr;
    if (o == nullptr || !(o->flags & ControllerOption::kInLabel))
      g += (g.empty() ? "" : ", ") + k + " = " + param_text(v);
  }
  return g.empty() ? "base" : g;
}

struct Row {
  std::string group, controller, status;
  double v2[8], vinf[8];  // 6 DOF, position norm, rotation norm
  double min_t, max_t;
};

std::string md_table(const std::vector<std::string>& head,
                     const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream os;
  os << "|";
  for (const auto& h : head) os << " " << h << " |";
  os << "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) os << (i < 2 ? " --- |" : " ---: |");
  os << "\n";
  for (const auto& r : rows) {
    os << "|";
    for (const auto& c : r) os << " " << c << " |";
    os << "\n";
  }
  return os.str();
}

void write_triple(const std::string& base, const std::vector<std::string>& head,
                  const std::vector<std::vector<std::string>>& rows, const std::string& title) {
  std::ostringstream csv;
  for (std::size_t i = 0; i < head.size(); ++i) csv << (i ? "," : "") << csv_field(head[i]);
  csv << "\n";
  nlohmann::json js = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t i = 0; i < r.size(); ++i) {
      csv << (i ? "," : "") << csv_field(r[i]);
      char* end = nullptr;
      const double d = std::strtod(r[i].c_str(), &end);
      if (!r[i].empty() && *end == '\0')
        o[head[i]] = d;
      else
        o[head[i]] = r[i];
    }
    csv << "\n";
    js.push_back(o);
  }
  write_file_atomic(base + ".csv", csv.str());
  write_file_atomic(base + ".json", js.dump(2) + "\n");
  write_file_atomic(base + ".md", "# " + title + "\n\n" + md_table(head, rows));
}

struct Claim {
  std::string claim, paper, ours, verdict, basis;
};

// A table: its header and its rows, as text.
struct Table {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
};

// runs.csv: one line per finished run, the axis values and every metric.
// Each run's pre-flight verdict: the one `cdpr study` computed before the runs, or (a merge of
// shards, a spec loaded without it) computed now, once for runs.csv and REPORT.md alike.
std::vector<std::string> preflight_tags(const Spec& spec) {
  if (spec.preflight.size() == spec.runs.size()) return spec.preflight;
  std::vector<std::string> tags;
  if (spec.runs.size() > kMaxPreflightRuns)
    tags.assign(spec.runs.size(), "unchecked");
  else
    for (const RunPreflight& v : preflight_runs(spec)) tags.push_back(v.tag());
  return tags;
}

void write_runs_csv(const Spec& spec, const std::vector<std::string>& preflight,
                    const std::map<std::size_t, nlohmann::json>& records, const std::string& out) {
  std::ostringstream csv;
  csv << "run_id";
  for (const Axis& a : spec.axes)
    for (const auto& p : a.paths) csv << "," << csv_field(p);
  csv << ",controller,status,stability,t_diverged_s";
  for (const char* g : {"rms", "max"})
    for (const char* d : kDofs) csv << "," << g << "_" << d;
  csv << ",rms_position_m,max_position_m,rms_rotation_deg,max_rotation_deg,min_tension_N,"
         "max_tension_N,time_below_min_s,td_infeasible_steps,simulated_s,gain_scale,plant_step_s,"
         "spectral_radius,tail_min_tension_N,oscillation_position,oscillation_rotation,"
         "max_internal_force_N,rms_internal_force_N,stability_reason,error";
  // Interference along the path (docs/MODEL.md §Interference), only for studies whose runs
  // check it (simulator.check_interference), so that the other tables keep their columns.
  bool interference = false;
  for (const auto& kv : records)
    interference = interference ||
                   (kv.second.contains("metrics") && kv.second["metrics"].contains("interference"));
  constexpr const char* kInterference[] = {"checked_steps", "steps", "cable_cable_steps",
                                           "cable_platform_steps", "min_cable_distance_m"};
  if (interference)
    for (const char* k : kInterference) csv << ",interference_" << k;
  // The pose estimator's error and effort (docs/MODEL.md §State estimation), likewise only for
  // studies with an estimator in the loop. Its wall times stay in the records (metrics.json,
  // the journal): a table is byte-identical whatever the machine and thread count.
  bool estimator = false;
  for (const auto& kv : records)
    estimator =
        estimator || (kv.second.contains("metrics") && kv.second["metrics"].contains("estimator"));
  constexpr const char* kEstimator[] = {
      "calls",          "failed",         "inconsistent",     "mean_iterations",
      "rms_position_m", "max_position_m", "rms_rotation_deg", "max_rotation_deg"};
  if (estimator)
    for (const char* k : kEstimator) csv << ",estimator_" << k;
  // The run's pre-flight verdict (cdpr check), last so that the columns before keep their place.
  csv << ",preflight\n";
  const std::vector<std::string>& verdicts = preflight;
  for (const Run& r : spec.runs) {
    auto it = records.find(r.id);
    if (it == records.end()) continue;  // not run yet (interrupted)
    const auto& rec = it->second;
    csv << r.id;
    for (const auto& [k, v] : r.params) csv << "," << csv_field(param_text(v));
    const std::string status = rec.value("status", std::string("failed"));
    csv << "," << controller_of(spec, r) << "," << status << "," << stability_of(rec) << ","
        << (status == "diverged" ? fmt(metric(rec, "", "t_diverged_s")) : std::string(""));
    for (const char* g : {"rms", "max"})
      for (const char* d : kDofs) csv << "," << fmt(metric(rec, g, d));
    csv << "," << fmt(metric(rec, "rms", "position_m")) << ","
        << fmt(metric(rec, "max", "position_m")) << "," << fmt(metric(rec, "rms", "rotation_deg"))
        << "," << fmt(metric(rec, "max", "rotation_deg")) << ","
        << fmt(metric(rec, "", "min_tension_N")) << "," << fmt(metric(rec, "", "max_tension_N"))
        << "," << fmt(metric(rec, "", "time_below_min_s")) << ","
        << fmt(metric(rec, "", "td_infeasible_steps")) << "," << fmt(metric(rec, "", "simulated_s"))
        << "," << fmt(metric(rec, "", "gain_scale")) << "," << fmt(metric(rec, "", "plant_step_s"))
        << "," << fmt(metric(rec, "", "spectral_radius")) << ","
        << fmt(metric(rec, "stability", "tail_min_tension_N")) << ","
        << fmt(metric(rec, "stability", "oscillation_position")) << ","
        << fmt(metric(rec, "stability", "oscillation_rotation")) << ","
        << fmt(metric(rec, "", "max_internal_force_N")) << ","
        << fmt(metric(rec, "", "rms_internal_force_N")) << ","
        << csv_field(rec.contains("metrics") && rec["metrics"].contains("stability")
                         ? rec["metrics"]["stability"].value("reason", std::string())
                         : std::string())
        << "," << csv_field(rec.value("error", std::string()));
    if (interference)
      for (const char* k : kInterference) csv << "," << fmt(metric(rec, "interference", k));
    if (estimator)
      for (const char* k : kEstimator) csv << "," << fmt(metric(rec, "estimator", k));
    csv << "," << csv_field(verdicts[static_cast<std::size_t>(&r - spec.runs.data())]) << "\n";
  }
  write_file_atomic(out + "/runs.csv", csv.str());
}

// The norms of each finished run, in run order: what the summaries below are made of.
std::vector<Row> finished_rows(const Spec& spec,
                               const std::map<std::size_t, nlohmann::json>& records) {
  std::vector<Row> rows;
  for (const Run& r : spec.runs) {
    auto it = records.find(r.id);
    if (it == records.end()) continue;
    const auto& rec = it->second;
    Row row;
    row.group = group_of(r);
    row.controller = controller_of(spec, r);
    row.status = stability_of(rec);
    for (int k = 0; k < 6; ++k) {
      row.v2[k] = metric(rec, "rms", kDofs[k]);
      row.vinf[k] = metric(rec, "max", kDofs[k]);
    }
    row.v2[6] = metric(rec, "rms", "position_m");
    row.v2[7] = metric(rec, "rms", "rotation_deg");
    row.vinf[6] = metric(rec, "max", "position_m");
    row.vinf[7] = metric(rec, "max", "rotation_deg");
    row.min_t = metric(rec, "", "min_tension_N");
    row.max_t = metric(rec, "", "max_tension_N");
    rows.push_back(row);
  }
  return rows;
}

// norms.{csv,json,md}: the table behind paper Fig. 7.
void write_norms(const Spec& spec, const std::vector<Row>& rows, const std::string& out) {
  std::vector<std::string> head = {"group", "controller", "norm", "stability"};
  head.insert(head.end(), std::begin(kDofs), std::end(kDofs));
  head.insert(head.end(), {"position_m", "rotation_deg", "min_tension_N"});
  std::vector<std::vector<std::string>> norms;
  for (const Row& r : rows)
    for (int n = 0; n < 2; ++n) {
      std::vector<std::string> line = {r.group, r.controller, n == 0 ? "2" : "inf", r.status};
      for (int k = 0; k < 8; ++k) line.push_back(fmt(n == 0 ? r.v2[k] : r.vinf[k]));
      line.push_back(fmt(r.min_t));
      norms.push_back(line);
    }
  write_triple(out + "/norms", head, norms,
               spec.name + ": 2-norm (RMS) and ∞-norm (max) of the tracking error per DOF");
}

// Integrated / IDC per group, both norms; no rows when no group has both controllers.
Table ratio_table(const std::vector<Row>& rows) {
  Table t;
  t.head = {"group", "norm"};
  t.head.insert(t.head.end(), std::begin(kDofs), std::end(kDofs));
  t.head.insert(t.head.end(), {"position_m", "rotation_deg"});
  std::set<std::string> groups;
  for (const Row& r : rows) groups.insert(r.group);
  for (const auto& g : groups) {
    const Row *idc = nullptr, *integ = nullptr;
    for (const Row& r : rows)
      if (r.group == g) {
        if (r.controller == "idc") idc = &r;
        if (r.controller == "integrated") integ = &r;
      }
    if (!idc || !integ) continue;
    for (int n = 0; n < 2; ++n) {
      std::vector<std::string> line = {g, n == 0 ? "2" : "inf"};
      for (int k = 0; k < 8; ++k) {
        const double a = n == 0 ? integ->v2[k] : integ->vinf[k];
        const double b = n == 0 ? idc->v2[k] : idc->vinf[k];
        line.push_back(fmt(a / b));
      }
      t.rows.push_back(line);
    }
  }
  return t;
}

// The paper's claims, from the runs of the "base" group.
std::vector<Claim> paper_claims(const std::vector<Row>& rows) {
  std::vector<Claim> claims;
  auto find = [&](const std::string& c) -> const Row* {
    for (const Row& r : rows)
      if (r.controller == c && r.group == "base") return &r;
    return nullptr;
  };
  const Row* in = find("integrated");
  const Row* idc = find("idc");
  const Row* jt = find("joint");
  auto verdict = [](bool ok) { return std::string(ok ? "holds" : "does not hold"); };
  if (in) {
    claims.push_back({"integrated: position error < 4 µm", "< 4 µm",
                      fmt_short(in->vinf[6] * 1e6) + " µm (max ‖e_p‖)",
                      verdict(verdicts::position_holds(in->vinf[6])),
                      "∞-norm of the Euclidean position error"});
    claims.push_back({"integrated: orientation error < 4e-5 deg", "< 4e-5 deg",
                      fmt_short(in->vinf[7]) + " deg (max ‖e_R‖)",
                      verdict(verdicts::rotation_holds(in->vinf[7])),
                      "∞-norm of the rotation-vector error"});
    claims.push_back({"tensions always positive (integrated)", "> 0 N",
                      "min " + fmt_short(in->min_t) + " N",
                      verdict(verdicts::tensions_positive(in->min_t)),
                      "lowest commanded tension over the run; t_min itself is 10 N"});
  }
  if (in && idc) {
    const char* what[4] = {"position 2-norm", "rotation 2-norm", "position ∞-norm",
                           "rotation ∞-norm"};
    const double a[4] = {in->v2[6], in->v2[7], in->vinf[6], in->vinf[7]};
    const double b[4] = {idc->v2[6], idc->v2[7], idc->vinf[6], idc->vinf[7]};
    for (int k = 0; k < 4; ++k) {
      const double red = verdicts::reduction_percent(a[k], b[k]);
      claims.push_back(
          {std::string("integrated 80% below IDC: ") + what[k], ">= 80% lower",
           fmt_short(red) + "% lower (" + fmt_short(a[k]) + " vs " + fmt_short(b[k]) + ")",
           verdict(verdicts::reduction_holds(a[k], b[k])), "Euclidean norm, integrated vs IDC"});
    }
    double worst = INFINITY;
    int worst_k = 0;
    for (int k = 0; k < 6; ++k)
      for (int n = 0; n < 2; ++n) {
        const double red =
            100.0 * (1.0 - (n ? in->vinf[k] / idc->vinf[k] : in->v2[k] / idc->v2[k]));
        if (red < worst) {
          worst = red;
          worst_k = k;
        }
      }
    claims.push_back({"integrated better than IDC in every DOF (Fig. 7)", "all 6 DOF, both norms",
                      "least reduction " + fmt_short(worst) + "% (" + kDofNames[worst_k] + ")",
                      verdict(worst > 0.0), "per-DOF 2- and ∞-norms"});
  }
  if (jt) {
    claims.push_back({"joint-space PD: about 1.5 mm (cited from [26])", "1.5e-3 m",
                      fmt_short(jt->vinf[6] * 1e3) + " mm",
                      verdict(verdicts::joint_position_about(jt->vinf[6])),
                      "∞-norm of the position error; 'about' taken as within a factor of 2"});
    claims.push_back({"joint-space PD: about 0.35e-3 deg (cited from [26])", "0.35e-3 deg",
                      fmt_short(jt->vinf[7]) + " deg",
                      verdict(verdicts::joint_rotation_about(jt->vinf[7])),
                      "∞-norm of the rotation error, within a factor of 2"});
  }
  return claims;
}

void write_claims(const Spec& spec, const std::vector<Claim>& claims, const std::string& out) {
  std::vector<std::vector<std::string>> crow;
  for (const Claim& c : claims) crow.push_back({c.claim, c.paper, c.ours, c.verdict, c.basis});
  write_triple(out + "/claims", {"claim", "paper", "ours", "verdict", "basis"}, crow,
               spec.name + ": the paper's claims against this reproduction");
}

// REPORT.md: the claims, the figures, the notes, the norms in µm / deg and the ratios.
void write_report(const Spec& spec, const std::vector<std::string>& preflight,
                  std::size_t runs_finished, const std::vector<Row>& rows, const Table& ratios,
                  const std::vector<Claim>& claims, const std::vector<std::string>& bad,
                  const std::string& out) {
  std::ostringstream rep;
  rep << "# Study `" << spec.name << "`\n\n";
  if (spec.raw.contains("description")) rep << spec.raw["description"].get<std::string>() << "\n\n";
  rep << "Made by `build/studies/cdpr study " << spec.file << "`. Spec hash `" << spec.hash << "`; "
      << runs_finished << " of " << spec.runs.size()
      << " runs finished. Tables: `runs.csv`, `norms.*`"
      << (ratios.rows.empty() ? "" : ", `ratio_integrated_to_idc.*`")
      << (claims.empty() ? "" : ", `claims.*`") << "; provenance in `manifest.json`.\n\n";
  if (!claims.empty()) {
    rep << "## The paper's claims\n\n";
    std::vector<std::vector<std::string>> crow;
    for (const Claim& c : claims)
      crow.push_back({c.claim, c.paper, c.ours, "**" + c.verdict + "**"});
    rep << md_table({"claim", "paper", "ours", "verdict"}, crow) << "\n";
  }
  if (spec.claims == "paper") {
    rep << "## Figures\n\n"
        << "Made from these tables by `/usr/bin/python3 plots/paper_figures.py` on this folder "
           "(captions in `FIGURES.md`).\n\n"
        << "![Fig. 4: desired path and cables](fig4_path.png)\n\n"
        << "![Fig. 5: integrated controller, pose error against time](fig5_errors.png)\n\n"
        << "![Fig. 6: cable tensions against time](fig6_tensions.png)\n\n"
        << "![Fig. 7: 2-norm and ∞-norm per DOF and controller](fig7_norms.png)\n\n";
  } else {
    rep << "Figures: `FIGURES.md`, made by `/usr/bin/python3 plots/study_plots.py` on this "
           "folder.\n\n";
  }
  if (spec.raw.contains("report_notes")) {
    rep << "## Assumptions and notes\n\n";
    for (const auto& n : spec.raw["report_notes"]) rep << "- " << n.get<std::string>() << "\n";
    rep << "\n";
  }
  // The runs whose pre-flight (cdpr check) was not clean, by verdict: a run that ended badly
  // may have been flagged before it started.
  std::map<std::string, std::vector<std::size_t>> flagged;
  for (std::size_t k = 0; k < preflight.size() && k < spec.runs.size(); ++k)
    if (preflight[k] != "clean" && preflight[k] != "unchecked")
      flagged[preflight[k]].push_back(spec.runs[k].id);
  if (!flagged.empty()) {
    rep << "## Pre-flight\n\n"
        << "Runs whose pre-flight (`cdpr check`) was not clean, by verdict (the `preflight` "
           "column of `runs.csv`):\n\n";
    for (const auto& [tag, ids] : flagged) {
      rep << "- " << tag << ": " << ids.size() << " run" << (ids.size() == 1 ? "" : "s") << " (";
      for (std::size_t k = 0; k < ids.size() && k < 30; ++k) rep << (k ? ", " : "") << ids[k];
      rep << (ids.size() > 30 ? ", ..." : "") << ")\n";
    }
    rep << "\n";
  }
  if (!bad.empty()) {
    rep << "## Runs that ended badly\n\n";
    for (const std::string& b : bad) rep << "- " << b << "\n";
    rep << "\n";
  }
  rep << "## Error norms (2-norm = RMS over the run, ∞-norm = max)\n\n"
      << "Position in µm, orientation in deg.\n\n";
  std::vector<std::vector<std::string>> t;
  for (const Row& r : rows)
    for (int n = 0; n < 2; ++n) {
      std::vector<std::string> line = {r.group, r.controller, n == 0 ? "2" : "∞", r.status};
      for (int k = 0; k < 8; ++k) {
        const double v = n == 0 ? r.v2[k] : r.vinf[k];
        line.push_back(fmt_short((k < 3 || k == 6) ? v * 1e6 : v));
      }
      t.push_back(line);
    }
  rep << md_table({"group", "controller", "norm", "stability", "x µm", "y µm", "z µm", "θx deg",
                   "θy deg", "θz deg", "‖p‖ µm", "‖θ‖ deg"},
                  t)
      << "\n";
  if (!ratios.rows.empty())
    rep << "## Integrated / IDC\n\n" << md_table(ratios.head, ratios.rows) << "\n";
  write_file_atomic(out + "/REPORT.md", rep.str());
}

}  // namespace

std::vector<std::string> bad_run_lines(const Spec& spec,
                                       const std::map<std::size_t, nlohmann::json>& records) {
  std::vector<std::string> lines;
  const SimOptions defaults;
  for (const Run& r : spec.runs) {
    auto it = records.find(r.id);
    if (it == records.end()) continue;
    const nlohmann::json& rec = it->second;
    std::string why;
    if (rec.value("status", std::string()) == "failed") {
      why = "failed: " + rec.value("error", std::string("(no message)"));
    } else if (rec.contains("metrics")) {
      double pos = defaults.diverge_position_m, rot = defaults.diverge_rotation_rad;
      const nlohmann::json& sc = r.scenario;
      if (sc.contains("simulator") && sc["simulator"].is_object() &&
          sc["simulator"].contains("divergence") && sc["simulator"]["divergence"].is_object()) {
        const nlohmann::json& d = sc["simulator"]["divergence"];
        if (d.contains("position_m") && d["position_m"].is_number())
          pos = d["position_m"].get<double>();
        if (d.contains("rotation_rad") && d["rotation_rad"].is_number())
          rot = d["rotation_rad"].get<double>();
      }
      why = why_in_words(rec["metrics"], pos, rot);
    }
    if (why.empty()) continue;
    std::string axes;
    for (const auto& [k, v] : r.params)
      axes += (axes.empty() ? "" : ", ") + k + " = " + param_text(v);
    lines.push_back("run " + std::to_string(r.id) + (axes.empty() ? "" : " (" + axes + ")") + ": " +
                    why);
  }
  return lines;
}

void print_bad_runs(const Spec& spec, const std::map<std::size_t, nlohmann::json>& records,
                    std::size_t cap) {
  const std::vector<std::string> lines = bad_run_lines(spec, records);
  for (std::size_t k = 0; k < lines.size() && k < cap; ++k)
    std::fprintf(stderr, "study %s: %s\n", spec.name.c_str(), lines[k].c_str());
  if (lines.size() > cap)
    std::fprintf(stderr, "study %s: and %zu more runs that ended badly (REPORT.md lists them)\n",
                 spec.name.c_str(), lines.size() - cap);
}

void write_tables(const Spec& spec, const std::map<std::size_t, nlohmann::json>& records,
                  const std::string& out) {
  const std::vector<std::string> preflight = preflight_tags(spec);
  write_runs_csv(spec, preflight, records, out);
  const std::vector<Row> rows = finished_rows(spec, records);
  write_norms(spec, rows, out);
  const Table ratios = ratio_table(rows);
  if (!ratios.rows.empty())
    write_triple(
        out + "/ratio_integrated_to_idc", ratios.head, ratios.rows,
        spec.name + ": integrated error / IDC error (the paper claims <= 0.2, i.e. 80% less)");
  std::vector<Claim> claims;
  if (spec.claims == "paper") {
    claims = paper_claims(rows);
    write_claims(spec, claims, out);
  }
  write_report(spec, preflight, records.size(), rows, ratios, claims, bad_run_lines(spec, records),
               out);
}

}  // namespace cdpr::study
