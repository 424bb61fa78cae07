#include "collapse/collapse_state.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace runout {

using nlohmann::json;

json exact(double v) {
  if (std::isfinite(v)) return v;
  if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
  return v > 0 ? "inf" : "-inf";
}

double from_exact(const json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan" || s == "-nan" || s == "inf" || s == "-inf") return std::strtod(s.c_str(), nullptr);
  }
  throw std::runtime_error("expected a number, got " + j.dump());
}

namespace {

json exact_array(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(exact(x));
  return a;
}

std::vector<double> doubles(const json& a) {
  std::vector<double> v;
  v.reserve(a.size());
  for (const auto& x : a) v.push_back(from_exact(x));
  return v;
}

json energies_json(const Energies& e) {
  return {exact(e.translational), exact(e.rotational), exact(e.potential)};
}

Energies energies_from(const json& j) {
  return {from_exact(j.at(0)), from_exact(j.at(1)), from_exact(j.at(2))};
}

json snapshot_json(const Snapshot& s) {
  return {{"t_tau_c", exact(s.t_tau_c)},
          {"front_x", exact(s.front.front_x)},
          {"front_index", s.front.front_index},
          {"height", exact(s.front.height)},
          {"count", s.front.count},
          {"n_main", s.n_main},
          {"all", energies_json(s.all)},
          {"main_mass", energies_json(s.main_mass)}};
}

Snapshot snapshot_from(const json& j) {
  Snapshot s;
  s.t_tau_c = from_exact(j.at("t_tau_c"));
  s.front.front_x = from_exact(j.at("front_x"));
  s.front.front_index = j.at("front_index").get<int>();
  s.front.height = from_exact(j.at("height"));
  s.front.count = j.at("count").get<std::size_t>();
  s.n_main = j.at("n_main").get<std::size_t>();
  s.all = energies_from(j.at("all"));
  s.main_mass = energies_from(j.at("main_mass"));
  return s;
}

json wet_json(const WetSample& w) {
  return {{"pore_pressure_norm", exact(w.pore_pressure_norm)},
          {"froude", exact(w.froude)},
          {"front_velocity", exact(w.front_velocity)},
          {"front_thickness", exact(w.front_thickness)},
          {"front_mixture_density", exact(w.front_mixture_density)},
          {"effective_stress_base_front", exact(w.effective_stress_base_front)},
          {"max_lattice_velocity", exact(w.max_lattice_velocity)},
          {"flow_front", exact(w.flow_front)}};
}

WetSample wet_from(const json& j) {
  WetSample w;
  w.pore_pressure_norm = from_exact(j.at("pore_pressure_norm"));
  w.froude = from_exact(j.at("froude"));
  w.front_velocity = from_exact(j.at("front_velocity"));
  w.front_thickness = from_exact(j.at("front_thickness"));
  w.front_mixture_density = from_exact(j.at("front_mixture_density"));
  w.effective_stress_base_front = from_exact(j.at("effective_stress_base_front"));
  w.max_lattice_velocity = from_exact(j.at("max_lattice_velocity"));
  w.flow_front = from_exact(j.at("flow_front"));
  return w;
}

}  // namespace

json collapse_state_to_json(const CollapseState& s) {
  json series = json::array(), profiles = json::array(), wet = json::array();
  for (const auto& sn : s.series) series.push_back(snapshot_json(sn));
  for (const auto& p : s.profiles)
    profiles.push_back({{"t_tau_c", exact(p.t_tau_c)},
                        {"from_final_state", p.from_final_state},
                        {"x", exact_array(p.x)},
                        {"h", exact_array(p.h)}});
  for (const auto& w : s.wet_series) wet.push_back(wet_json(w));
  return {{"format", kCollapseStateFormat},
          {"k", s.k},
          {"step", s.step},
          {"next_checkpoint_tau_c", exact(s.next_checkpoint_tau_c)},
          {"step0", s.step0},
          {"n_discs", s.n_discs},
          {"E_0", exact(s.E_0)},
          {"rest_ke_norm", exact(s.rest_ke_norm)},
          {"initial",
           {{"packing_box", exact(s.packing_box)},
            {"packing_bulk", exact(s.packing_bulk)},
            {"height", exact(s.column_height)},
            {"length", exact(s.column_length)}}},
          {"column",
           {{"deposited", s.deposited},
            {"compaction_steps", s.compaction_steps},
            {"relax_time_s", exact(s.relax_time_s)},
            {"relax_steps", s.relax_steps},
            {"relax_converged", s.relax_converged},
            {"relax_final_ke_ratio", exact(s.relax_final_ke_ratio)},
            {"preparation_wall_s", exact(s.preparation_wall_s)},
            {"cache", s.column_cache},
            {"key", s.column_key},
            {"entry", s.column_entry}}},
          {"rest_wall_s", exact(s.rest_wall_s)},
          {"rest_steps", s.rest_steps},
          {"timers0",
           {{"mapping_s", exact(s.timers0.mapping_s)},
            {"fluid_s", exact(s.timers0.fluid_s)},
            {"exchange_s", exact(s.timers0.exchange_s)},
            {"fluid_steps", s.timers0.fluid_steps}}},
          {"series", series},
          {"profiles", profiles},
          {"wet_series", wet},
          {"aoa", {exact(s.aoa.min_deg), exact(s.aoa.max_deg), s.aoa.samples}},
          {"aoa_done", s.aoa_done},
          {"vortices", {{"count", s.vortices.count}, {"peak_speed", exact(s.vortices.peak_speed)}}},
          {"vortices_done", s.vortices_done},
          {"pore_done", s.pore_done},
          {"pore_pressure_tau_c", exact(s.pore_pressure_tau_c)},
          {"quiet", exact(s.quiet)},
          {"measure_s", exact(s.measure_s)},
          {"collapse_wall_s", exact(s.collapse_wall_s)},
          {"total_wall_s", exact(s.total_wall_s)},
          {"checkpoint_wall_s", exact(s.checkpoint_wall_s)}};
}

CollapseState collapse_state_from_json(const json& j) {
  try {
    if (j.at("format").get<int>() != kCollapseStateFormat)
      throw std::runtime_error("measurement state format " + j.at("format").dump() + ", this build reads " +
                               std::to_string(kCollapseStateFormat));
    CollapseState s;
    s.k = j.at("k").get<std::size_t>();
    s.step = j.at("step").get<long long>();
    s.next_checkpoint_tau_c = from_exact(j.at("next_checkpoint_tau_c"));
    s.step0 = j.at("step0").get<long long>();
    s.n_discs = j.at("n_discs").get<std::size_t>();
    s.E_0 = from_exact(j.at("E_0"));
    s.rest_ke_norm = from_exact(j.at("rest_ke_norm"));
    const json& in = j.at("initial");
    s.packing_box = from_exact(in.at("packing_box"));
    s.packing_bulk = from_exact(in.at("packing_bulk"));
    s.column_height = from_exact(in.at("height"));
    s.column_length = from_exact(in.at("length"));
    const json& c = j.at("column");
    s.deposited = c.at("deposited").get<std::size_t>();
    s.compaction_steps = c.at("compaction_steps").get<long long>();
    s.relax_time_s = from_exact(c.at("relax_time_s"));
    s.relax_steps = c.at("relax_steps").get<long long>();
    s.relax_converged = c.at("relax_converged").get<bool>();
    s.relax_final_ke_ratio = from_exact(c.at("relax_final_ke_ratio"));
    s.preparation_wall_s = from_exact(c.at("preparation_wall_s"));
    s.column_cache = c.at("cache").get<std::string>();
    s.column_key = c.at("key").get<std::string>();
    s.column_entry = c.at("entry").get<std::string>();
    s.rest_wall_s = from_exact(j.at("rest_wall_s"));
    s.rest_steps = j.at("rest_steps").get<long long>();
    const json& t = j.at("timers0");
    s.timers0 = {from_exact(t.at("mapping_s")), from_exact(t.at("fluid_s")), from_exact(t.at("exchange_s")),
                 t.at("fluid_steps").get<long>()};
    for (const auto& sn : j.at("series")) s.series.push_back(snapshot_from(sn));
    for (const auto& p : j.at("profiles"))
      s.profiles.push_back({from_exact(p.at("t_tau_c")), p.at("from_final_state").get<bool>(),
                            doubles(p.at("x")), doubles(p.at("h"))});
    for (const auto& w : j.at("wet_series")) s.wet_series.push_back(wet_from(w));
    const json& a = j.at("aoa");
    s.aoa = {from_exact(a.at(0)), from_exact(a.at(1)), a.at(2).get<std::size_t>()};
    s.aoa_done = j.at("aoa_done").get<bool>();
    s.vortices = {j.at("vortices").at("count").get<int>(), from_exact(j.at("vortices").at("peak_speed"))};
    s.vortices_done = j.at("vortices_done").get<bool>();
    s.pore_done = j.at("pore_done").get<bool>();
    s.pore_pressure_tau_c = from_exact(j.at("pore_pressure_tau_c"));
    s.quiet = from_exact(j.at("quiet"));
    s.measure_s = from_exact(j.at("measure_s"));
    s.collapse_wall_s = from_exact(j.at("collapse_wall_s"));
    s.total_wall_s = from_exact(j.at("total_wall_s"));
    s.checkpoint_wall_s = from_exact(j.at("checkpoint_wall_s"));
    // One snapshot per sample measured (and one wet sample each, submerged).
    if (s.series.size() != s.k + 1 || (!s.wet_series.empty() && s.wet_series.size() != s.k + 1))
      throw std::runtime_error(std::to_string(s.series.size()) + " snapshots for sample index " +
                               std::to_string(s.k));
    return s;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("malformed measurement state: ") + e.what());
  }
}

}  // namespace runout
