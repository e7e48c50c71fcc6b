// Identification's estimates files (see ident_json.hpp), and the built-in reader of a scenario's
// controller.model.identified.
#include "cdpr/io/ident_json.hpp"

#include <cmath>

#include "cdpr/io/json_view.hpp"
#include "cdpr/io/scenario_json.hpp"

namespace cdpr {

nlohmann::json result_to_json(const IdResult& r, const std::string& kind) {
  using nlohmann::json;
  auto num = [](double x) -> json {
    if (std::isfinite(x)) return x;
    return nullptr;
  };
  json est = json::object();
  for (const auto& e : r.estimates)
    est[e.name] = {{"value", e.value}, {"sigma", num(e.sigma)}, {"identifiable", e.identifiable}};
  json unid = r.identifiability.unidentifiable;
  json res = json::array();
  for (double x : r.residual_rms) res.push_back(x);
  json model;
  const RobotParams& p = r.params;
  if (kind == "dynamics") {
    model["mass_kg"] = p.mass_kg;
    model["com_platform_m"] = {p.com_platform_m.x(), p.com_platform_m.y(), p.com_platform_m.z()};
    json I = json::array();
    for (int i = 0; i < 3; ++i)
      I.push_back({p.inertia_kg_m2(i, 0), p.inertia_kg_m2(i, 1), p.inertia_kg_m2(i, 2)});
    model["inertia_kg_m2"] = I;
    model["cable_density_kg_per_m"] = p.cable_density_kg_per_m;
  } else {
    json A = json::array(), B = json::array();
    for (const auto& a : p.frame_anchors_m) A.push_back({a.x(), a.y(), a.z()});
    for (const auto& b : p.platform_anchors_m) B.push_back({b.x(), b.y(), b.z()});
    model["frame_anchors_m"] = A;
    model["platform_anchors_m"] = B;
  }
  json out = {{"kind", kind},
              {"success", r.success},
              {"failure_reason", r.failure_reason},
              {"solver_usable", r.solver_usable},
              {"message", r.message},
              {"solver_log", r.solver_log},
              {"estimates", est},
              {"identifiability",
               {{"num_parameters", r.identifiability.num_parameters},
                {"rank", r.identifiability.rank},
                {"condition_number", num(r.identifiability.condition_number)},
                {"unidentifiable", unid}}},
              {"covariance", r.covariance_ok ? "ceres" : "pseudo_inverse"},
              {"sigma_from_residuals", r.sigma_from_residuals},
              {"reduced_chi2", r.reduced_chi2},
              {"residual_rms", res},
              {"num_samples", r.num_samples},
              {"num_residuals", r.num_residuals},
              {"num_outliers", r.num_outliers},
              {"iterations", r.iterations},
              {"initial_cost", r.initial_cost},
              {"final_cost", r.final_cost},
              {"time_s", r.time_s},
              {"model", model}};
  if (kind == "dynamics") {
    out["relative_residual"] = r.relative_residual;
    out["excluded_samples"] = {{"slack", r.excluded_slack}, {"saturated", r.excluded_saturated}};
    json b = json::array();
    for (int k = 0; k < 6; ++k) b.push_back(r.bias[k]);
    out["bias_wrench"] = b;
  }
  return out;
}

RobotParams apply_identified(const RobotParams& base, const nlohmann::json& estimates,
                             const std::string& source) {
  RobotParams p = base;
  auto apply_model = [&](const JsonView& v) {
    v.require_object();
    if (v.has("mass_kg")) p.mass_kg = v.positive("mass_kg");
    if (v.has("com_platform_m")) p.com_platform_m = v.vec3("com_platform_m");
    if (v.has("cable_density_kg_per_m")) {
      p.cable_density_kg_per_m = v.number("cable_density_kg_per_m");
      if (p.cable_density_kg_per_m < 0)
        v.fail_field("cable_density_kg_per_m", "expected a density >= 0");
    }
    if (v.has("inertia_kg_m2")) {
      const JsonView I = v.at("inertia_kg_m2");
      I.require_array();
      if (I.size() != 3) I.fail("expected 3 rows of 3 numbers, got " + describe_json(I.raw()));
      for (std::size_t r = 0; r < 3; ++r) {
        const Vec3 row = I.at(r).as_vec3();
        for (int c = 0; c < 3; ++c) p.inertia_kg_m2(static_cast<int>(r), c) = row[c];
      }
    }
    auto anchors = [&](const char* key, std::vector<Vec3>& out) {
      if (!v.has(key)) return;
      const JsonView A = v.at(key);
      A.require_array();
      if (A.size() != out.size())
        A.fail("expected " + std::to_string(out.size()) + " anchors, got " +
               std::to_string(A.size()));
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = A.at(i).as_vec3();
    };
    anchors("frame_anchors_m", p.frame_anchors_m);
    anchors("platform_anchors_m", p.platform_anchors_m);
  };
  const JsonView root(estimates, source);
  root.require_object();
  // Estimates from a failed fit are diagnostics, not a model: refuse them by name.
  auto refuse_failed = [](const JsonView& v, const std::string& where) {
    if (!v.has("success")) return;
    const nlohmann::json& ok = v.raw().at("success");
    if (ok.is_boolean() && ok.get<bool>()) return;
    std::string reason;
    if (v.raw().contains("failure_reason") && v.raw().at("failure_reason").is_string())
      reason = v.raw().at("failure_reason").get<std::string>();
    v.fail_field("success", "the " + where + " estimates are marked unsuccessful" +
                                (reason.empty() ? "" : " (" + reason + ")") +
                                "; refusing to use them as a model");
  };
  refuse_failed(root, "identification");
  for (const char* k : {"dynamics", "kinematics"})
    if (root.has(k)) refuse_failed(root.at(k), k);
  bool any = false;
  if (root.has("model")) {
    apply_model(root.at("model"));
    any = true;
  }
  for (const char* k : {"dynamics", "kinematics"})
    if (root.has(k) && root.at(k).has("model")) {
      apply_model(root.at(k).at("model"));
      any = true;
    }
  if (!any) root.fail("expected a \"model\" object (or dynamics.model / kinematics.model)");
  p.name += " (identified)";
  return p;
}

namespace detail {
IdentifiedParamsReader builtin_identified_params_reader() {
  return [](const RobotParams& base, const std::string& path) {
    return apply_identified(base, read_json_file(path), path);
  };
}
}  // namespace detail

}  // namespace cdpr
