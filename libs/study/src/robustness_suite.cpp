// `--suite robustness`: a seeded Monte Carlo over plant errors (deploy/studies/robustness.yaml).
// Each draw changes the plant alone; every scheme flies every draw. The draws split into shards
// (`--shard I/N`) whose partial results merge into the summary a single run writes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "gustguard/config/reader.hpp"
#include "gustguard/sim/run.hpp"
#include "gustguard/study/suite.hpp"
#include "report.hpp"
#include "runner.hpp"

namespace gustguard::study {

using config::ConfigReader;
using config::Range;
using nlohmann::json;
using scenario::Scenario;
using namespace detail;

namespace {

namespace fs = std::filesystem;

// One 53-bit uniform in [0, 1) from (seed, draw, factor): the same value whichever shard draws it
// and whatever other factors the file names (no std:: distribution, whose output the standard
// leaves to the implementation).
double uniform(std::uint64_t seed, long draw, size_t factor) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(draw), static_cast<std::uint32_t>(factor)};
  std::mt19937_64 g(seq);
  return static_cast<double>(g() >> 11) * 0x1.0p-53;
}

}  // namespace

RobustnessStudy load_robustness_study(const std::string& path) {
  ConfigReader r(path);
  RobustnessStudy st;
  st.file = fs::absolute(path).string();
  st.name = r.string("name", fs::path(path).stem().string());
  r.string("description", std::string());
  st.draws = r.integer("draws", std::nullopt, Range::closed(1, 1000000));
  st.quick_draws = r.integer("quick_draws", 8, Range::closed(1, 1000000));
  st.seed = static_cast<std::uint64_t>(r.integer("seed", 1, Range::closed(0, 4294967295.0)));
  st.duration_s = r.number("duration_s", 5.0, {0.0, 3600.0, true, false});
  st.gust_mps = r.number("gust_mps", 4.0, Range::closed(0.0, 50.0));
  st.lco_removed_deg = r.number("lco_removed_deg", 0.05, {0.0, 90.0, true, false});
  for (const std::string& k : r.keys("schemes")) {
    st.schemes.push_back({k, r.string("schemes." + k, std::nullopt)});
  }
  if (st.schemes.empty()) r.fail("schemes", "expected at least one label: base scenario");
  for (const std::string& k : r.keys("factors")) {
    const std::string key = "factors." + k;
    double unused = 0.0;
    if (k != "k_a0" && k != "flap" && k != "sensor_delay_ms" &&
        !model::scalar_parameter(model::Params{}, k, &unused)) {
      r.fail(key, "expected a parameter of the wing, k_a0, flap or sensor_delay_ms");
    }
    RobustnessFactor f;
    f.name = k;
    const bool scale = r.has(key + ".scale"), value = r.has(key + ".value");
    if (scale == value) r.fail(key, "expected exactly one of scale: [lo, hi] or value: [lo, hi]");
    if (k == "sensor_delay_ms" && scale) r.fail(key + ".scale", "expected value: [lo, hi] in ms");
    f.scale = scale;
    const std::string rk = key + (scale ? ".scale" : ".value");
    const std::vector<double> lohi = r.numbers(
        rk, std::nullopt, 2, k == "sensor_delay_ms" ? Range::closed(0.0, 1000.0) : Range{});
    f.lo = lohi[0];
    f.hi = lohi[1];
    if (!(f.lo <= f.hi)) r.fail(rk, "expected lo <= hi");
    f.log = r.boolean(key + ".log", false);
    if (f.log && !(f.lo > 0.0)) r.fail(key + ".log", "expected a range above zero to draw in log");
    st.factors.push_back(f);
  }
  const std::vector<double> ns = r.numbers("noise_std", std::vector<double>(model::kNx, 0.0),
                                           model::kNx, Range::closed(0.0, 10.0));
  std::copy(ns.begin(), ns.end(), st.noise_std.begin());
  const std::vector<double> sc =
      r.numbers("noise_scale", std::vector<double>{0.0, 0.0}, 2, Range::closed(0.0, 100.0));
  st.noise_lo = sc[0];
  st.noise_hi = sc[1];
  if (!(st.noise_lo <= st.noise_hi)) r.fail("noise_scale", "expected lo <= hi");
  r.finish();
  return st;
}

std::map<std::string, double> robustness_draw(const RobustnessStudy& st, long draw) {
  std::map<std::string, double> v;
  for (size_t i = 0; i < st.factors.size(); ++i) {
    const RobustnessFactor& f = st.factors[i];
    const double u = uniform(st.seed, draw, i);
    double x = f.log ? std::exp(std::log(f.lo) + u * (std::log(f.hi) - std::log(f.lo)))
                     : f.lo + u * (f.hi - f.lo);
    if (f.name == "sensor_delay_ms") x = std::min(f.hi, std::floor(f.lo + u * (f.hi - f.lo + 1)));
    v[f.name] = x;
  }
  v["noise_scale"] =
      st.noise_lo + uniform(st.seed, draw, st.factors.size()) * (st.noise_hi - st.noise_lo);
  return v;
}

void apply_robustness_draw(const RobustnessStudy& st, long draw,
                           const std::map<std::string, double>& d, Scenario* s) {
  const model::Params& m = s->params;
  auto set = [&](const std::string& key, double model_value, const RobustnessFactor& f) {
    s->plant_parameter_overrides[key] = f.scale ? model_value * d.at(f.name) : d.at(f.name);
  };
  for (const RobustnessFactor& f : st.factors) {
    if (f.name == "k_a0") {
      set(model::ka_key(0), m.k_a[0], f);
    } else if (f.name == "flap") {
      set("c_mb", m.c_mb, f);
      set("c_lb", m.c_lb, f);
    } else if (f.name == "sensor_delay_ms") {
      s->sensors.delay_ms = d.at(f.name);
    } else {
      double v = 0.0;
      model::scalar_parameter(m, f.name, &v);
      set(f.name, v, f);
    }
  }
  for (int i = 0; i < model::kNx; ++i)
    s->sensors.noise_std[i] = st.noise_std[i] * d.at("noise_scale");
  // The noise of each draw its own, the same in every shard.
  s->sensors.seed = static_cast<unsigned long>(
      (st.seed + 7919u * static_cast<std::uint64_t>(draw)) & 0xffffffffu);
  scenario::resolve_parameters(*s);
}

json run_robustness_draws(const SuiteOptions& o, const RobustnessStudy& st, const Log& log) {
  const long draws = o.quick ? st.quick_draws : st.draws;
  std::map<std::string, Scenario> base;
  for (const auto& [label, file] : st.schemes) {
    base[label] = scenario::load_scenario(o.scenarios_dir + "/" + file + ".yaml");
  }
  std::vector<Case> cases;
  struct Which {
    long draw;
    std::string label;
    std::map<std::string, double> factors;
  };
  std::vector<Which> which;
  for (long i = o.shard_index; i < draws; i += o.shard_count) {
    const std::map<std::string, double> d = robustness_draw(st, i);
    for (const auto& [label, file] : st.schemes) {
      Scenario s = variant(base.at(label), label + "_draw" + std::to_string(i), st.gust_mps,
                           o.quick ? std::min(st.duration_s, 3.0) : st.duration_s);
      apply_robustness_draw(st, i, d, &s);
      cases.push_back({s.name, s, false, false});
      which.push_back({i, label, d});
    }
  }
  log("robustness: " + std::to_string(cases.size()) + " runs (shard " +
      std::to_string(o.shard_index + 1) + "/" + std::to_string(o.shard_count) + ")");
  const std::vector<json> res = run_cases(cases, o, "", log, "robustness");
  json runs = json::array();
  for (size_t k = 0; k < res.size(); ++k) {
    const json& sm = res[k]["summary"];
    json r = {{"draw", which[k].draw},
              {"scheme", which[k].label},
              {"factors", which[k].factors},
              {"peak_pitch_deg", sm["peak_pitch_deg"]},
              {"lco_pitch_amplitude_deg", sm["lco_pitch_amplitude_deg"]},
              {"lco_rms_amplitude_deg", sm["lco_rms_amplitude_deg"]},
              {"time_above_20deg_s", sm["time_above_20deg_s"]},
              {"wall_s", sm["wall_s"]}};
    if (sm.contains("nmpc")) r["solver_failures"] = sm["nmpc"]["failures"];
    if (sm.contains("command_saturation_share"))
      r["command_saturation_share"] = sm["command_saturation_share"];
    runs.push_back(r);
  }
  return runs;
}

namespace {

constexpr double kLargeLcoDeg = 0.5;  // [deg] an LCO no sensor noise makes

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(v.size() - 1, i + 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

}  // namespace

json summarize_robustness(const RobustnessStudy& st, const SuiteOptions& o, json runs) {
  std::sort(runs.begin(), runs.end(), [](const json& a, const json& b) {
    return std::make_pair(a["draw"].get<long>(), a["scheme"].get<std::string>()) <
           std::make_pair(b["draw"].get<long>(), b["scheme"].get<std::string>());
  });
  std::vector<std::string> factor_names;
  for (const RobustnessFactor& f : st.factors) factor_names.push_back(f.name);
  factor_names.push_back("noise_scale");
  json schemes = json::array();
  for (const auto& [label, file] : st.schemes) {
    std::vector<double> peaks, lco, above, sat;
    long rms_removed = 0, large = 0;
    // Below 0.05 deg of the half peak-to-peak, sensor noise alone can keep a draw (the INDI
    // loop's response to the reference noise is 0.05-0.1 deg): the draws of the lowest third of
    // noise, and the draws that keep an LCO of 0.5 deg or more, tell a kept LCO from the noise.
    long quiet = 0, quiet_removed = 0;
    std::vector<bool> failed;
    std::vector<std::map<std::string, double>> fac;
    long solver_failures = 0, draws_with_solver_failures = 0;
    for (const json& r : runs) {
      if (r["scheme"] != label) continue;
      peaks.push_back(r["peak_pitch_deg"]);
      lco.push_back(r["lco_pitch_amplitude_deg"]);
      above.push_back(r["time_above_20deg_s"]);
      failed.push_back(!(lco.back() < st.lco_removed_deg));
      rms_removed += r.value("lco_rms_amplitude_deg", 1e300) < st.lco_removed_deg ? 1 : 0;
      large += lco.back() >= kLargeLcoDeg ? 1 : 0;
      const double ns = r["factors"].value("noise_scale", 0.0);
      if (ns <= st.noise_lo + (st.noise_hi - st.noise_lo) / 3.0) {
        ++quiet;
        quiet_removed += failed.back() ? 0 : 1;
      }
      fac.push_back(r["factors"].get<std::map<std::string, double>>());
      if (r.contains("command_saturation_share")) sat.push_back(r["command_saturation_share"]);
      const long sf = r.value("solver_failures", 0L);
      solver_failures += sf;
      draws_with_solver_failures += sf > 0 ? 1 : 0;
    }
    const double n = static_cast<double>(lco.size());
    const double nfail = static_cast<double>(std::count(failed.begin(), failed.end(), true));
    // Which factors the failures line up with: the failure share in the lowest and highest
    // third of each factor's range, and the correlation of the factor with failing.
    json sens = json::array();
    for (const std::string& fn : factor_names) {
      double lo_v = 1e300, hi_v = -1e300;
      for (const auto& f : fac) {
        lo_v = std::min(lo_v, f.at(fn));
        hi_v = std::max(hi_v, f.at(fn));
      }
      const double t1 = lo_v + (hi_v - lo_v) / 3.0, t2 = hi_v - (hi_v - lo_v) / 3.0;
      double nl = 0, fl = 0, nh = 0, fh = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
      for (size_t i = 0; i < fac.size(); ++i) {
        const double x = fac[i].at(fn), y = failed[i] ? 1.0 : 0.0;
        if (x <= t1) {
          nl += 1;
          fl += y;
        }
        if (x >= t2) {
          nh += 1;
          fh += y;
        }
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
      }
      const double vx = n * sxx - sx * sx, vy = n * syy - sy * sy;
      const double corr = vx > 0 && vy > 0 ? (n * sxy - sx * sy) / std::sqrt(vx * vy) : 0.0;
      sens.push_back({{"factor", fn},
                      {"failed_share_low_third", nl > 0 ? fl / nl : 0.0},
                      {"failed_share_high_third", nh > 0 ? fh / nh : 0.0},
                      {"correlation", corr}});
    }
    json row = {{"scheme", label},
                {"base_scenario", file},
                {"draws", lco.size()},
                {"lco_removed_share", n > 0 ? (n - nfail) / n : 0.0},
                // The same threshold on sqrt(2) x the RMS: what is left when the draws whose
                // peak-to-peak only sensor noise widens are counted as removed.
                {"lco_removed_rms_share", n > 0 ? static_cast<double>(rms_removed) / n : 0.0},
                {"lco_removed_share_quietest_third",
                 quiet > 0 ? static_cast<double>(quiet_removed) / static_cast<double>(quiet) : 0.0},
                {"draws_quietest_third", quiet},
                {"draws_keeping_large_lco", large},
                {"peak_pitch_deg_p50", quantile(peaks, 0.5)},
                {"peak_pitch_deg_p90", quantile(peaks, 0.9)},
                {"peak_pitch_deg_max", quantile(peaks, 1.0)},
                {"lco_deg_p50", quantile(lco, 0.5)},
                {"lco_deg_p90", quantile(lco, 0.9)},
                {"lco_deg_max", quantile(lco, 1.0)},
                {"draws_above_20deg",
                 std::count_if(above.begin(), above.end(), [](double a) { return a > 0.0; })},
                {"time_above_20deg_s_mean",
                 n > 0 ? std::accumulate(above.begin(), above.end(), 0.0) / n : 0.0},
                {"solver_failures", solver_failures},
                {"draws_with_solver_failures", draws_with_solver_failures},
                {"command_saturation_share_mean",
                 sat.empty() ? json(nullptr)
                             : json(std::accumulate(sat.begin(), sat.end(), 0.0) /
                                    static_cast<double>(sat.size()))},
                {"sensitivity", sens}};
    schemes.push_back(row);
  }
  json factors = json::array();
  for (const RobustnessFactor& f : st.factors) {
    factors.push_back(
        {{"name", f.name}, {"scale", f.scale}, {"lo", f.lo}, {"hi", f.hi}, {"log", f.log}});
  }
  return {{"suite", "robustness"},
          {"study", st.name},
          {"study_file", st.file},
          {"quick", o.quick},
          {"draws", o.quick ? st.quick_draws : st.draws},
          {"seed", st.seed},
          {"gust_mps", st.gust_mps},
          {"lco_removed_deg", st.lco_removed_deg},
          {"factors", factors},
          {"noise_std", st.noise_std},
          {"noise_scale", {st.noise_lo, st.noise_hi}},
          {"schemes", schemes},
          {"runs", runs}};
}

namespace {

std::string robustness_report(const json& sm) {
  std::string r = "# Robustness to model error\n\n";
  r += "Study `" + sm["study"].get<std::string>() + "` (" +
       fs::path(sm["study_file"].get<std::string>()).filename().string() +
       "): " + std::to_string(sm["draws"].get<long>()) + " draws, seed " +
       std::to_string(sm["seed"].get<long>()) + ", G = " + fmt("%g", sm["gust_mps"]) +
       " m/s; each draw changes the plant alone, every scheme flies it. LCO removed: under " +
       fmt("%g", sm["lco_removed_deg"]) +
       " deg, half the peak-to-peak pitch over the last second; by RMS: sqrt(2) x its RMS under "
       "the same threshold (a sine's amplitude; sensor noise widens the peak-to-peak about 2.3 "
       "times more than the RMS).\n\n";
  r += "| factor | range | drawn |\n|---|---|---|\n";
  for (const json& f : sm["factors"]) {
    r += "| " + f["name"].get<std::string>() + " | " + (f["scale"].get<bool>() ? "x" : "") +
         fmt("%g", f["lo"]) + " - " + (f["scale"].get<bool>() ? "x" : "") + fmt("%g", f["hi"]) +
         " | " + (f["log"].get<bool>() ? "log-uniform" : "uniform") + " |\n";
  }
  r += "| noise_scale (x the reference noise) | " + fmt("%g", sm["noise_scale"][0]) + " - " +
       fmt("%g", sm["noise_scale"][1]) + " | uniform |\n\n";
  r += "| scheme | draws | LCO removed | removed, by RMS | removed, quietest third of noise | "
       "draws keeping 0.5 deg or more | peak pitch p50 / p90 / max [deg] | LCO p50 / p90 / max "
       "[deg] | draws above 20 deg | solver failures (draws) | flap saturated "
       "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& s : sm["schemes"]) {
    r += "| " + s["scheme"].get<std::string>() + " | " + std::to_string(s["draws"].get<long>()) +
         " | " + pct(100.0 * s["lco_removed_share"].get<double>()) + " | " +
         pct(100.0 * s["lco_removed_rms_share"].get<double>()) + " | " +
         pct(100.0 * s["lco_removed_share_quietest_third"].get<double>()) + " (" +
         std::to_string(s["draws_quietest_third"].get<long>()) + ") | " +
         std::to_string(s["draws_keeping_large_lco"].get<long>()) + " | " +
         fmt("%.2f", s["peak_pitch_deg_p50"]) + " / " + fmt("%.2f", s["peak_pitch_deg_p90"]) +
         " / " + fmt("%.2f", s["peak_pitch_deg_max"]) + " | " + fmt("%.3f", s["lco_deg_p50"]) +
         " / " + fmt("%.3f", s["lco_deg_p90"]) + " / " + fmt("%.3f", s["lco_deg_max"]) + " | " +
         std::to_string(s["draws_above_20deg"].get<long>()) + " | " +
         std::to_string(s["solver_failures"].get<long>()) + " (" +
         std::to_string(s["draws_with_solver_failures"].get<long>()) + ") | " +
         (s["command_saturation_share_mean"].is_null()
              ? std::string("-")
              : pct(100.0 * s["command_saturation_share_mean"].get<double>())) +
         " |\n";
  }
  r += "\nWhere the failures lie: the share of draws that keep the LCO in the lowest and the "
       "highest third of each factor's range, and the correlation of the factor with keeping "
       "it.\n\n| scheme | factor | failed, low third | failed, high third | correlation "
       "|\n|---|---|---|---|---|\n";
  for (const json& s : sm["schemes"]) {
    for (const json& f : s["sensitivity"]) {
      r += "| " + s["scheme"].get<std::string>() + " | " + f["factor"].get<std::string>() + " | " +
           pct(100.0 * f["failed_share_low_third"].get<double>()) + " | " +
           pct(100.0 * f["failed_share_high_third"].get<double>()) + " | " +
           fmt("%+.2f", f["correlation"]) + " |\n";
    }
  }
  return r;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return json::parse(in);
}

void write_robustness(const SuiteOptions& o, const RobustnessStudy& st, const json& runs,
                      double wall_s, const std::string& start, const Log& log) {
  json sm = summarize_robustness(st, o, runs);
  sm["wall_s"] = wall_s;
  Scenario base =
      scenario::load_scenario(o.scenarios_dir + "/" + st.schemes.front().second + ".yaml");
  write_outputs(o, "robustness", sm, base, wall_s, start, robustness_report(sm), log);
}

}  // namespace

json run_robustness_suite(const SuiteOptions& o, const Log& log) {
  const SuiteContext ctx = begin_suite(o, false);
  const RobustnessStudy st = load_robustness_study(o.study_file);
  const json runs = run_robustness_draws(o, st, log);
  const double wall = ctx.run.elapsed_s();
  if (o.shard_count > 1) {
    // A share of the study: its runs, to be merged (gustguard-sim --merge).
    const json partial = {{"suite", "robustness"}, {"study_file", st.file},
                          {"quick", o.quick},      {"shard", {o.shard_index, o.shard_count}},
                          {"wall_s", wall},        {"runs", runs}};
    sim::write_json(partial, o.out_dir + "/partial.json");
    log("robustness: shard " + std::to_string(o.shard_index + 1) + "/" +
        std::to_string(o.shard_count) + " wrote " + o.out_dir + "/partial.json");
    return partial;
  }
  write_robustness(o, st, runs, wall, ctx.run.start, log);
  return read_json(o.out_dir + "/summary.json");
}

json merge_suite(const std::vector<std::string>& dirs, const SuiteOptions& o, const Log& log) {
  const SuiteStart start{std::chrono::steady_clock::now(), sim::now_iso8601(), ""};
  fs::create_directories(o.out_dir);
  json runs = json::array();
  std::string study_file;
  bool quick = false;
  long count = -1;
  std::set<long> shards;
  double wall = 0.0;
  for (const std::string& d : dirs) {
    const std::string path = d + "/partial.json";
    const json p = read_json(path);
    if (p.value("suite", "") != "robustness") {
      throw config::ConfigError(path, "suite", 0,
                                "expected a partial result of --suite robustness");
    }
    const long i = p["shard"][0], n = p["shard"][1];
    if (count < 0) {
      count = n;
      study_file = p["study_file"];
      quick = p["quick"];
    }
    if (n != count || p["study_file"] != study_file || p["quick"] != quick) {
      throw config::ConfigError(path, "shard", 0,
                                "expected a shard of the same study (" + study_file + ", " +
                                    std::to_string(count) + " shards, the same --quick)");
    }
    if (!shards.insert(i).second) {
      throw config::ConfigError(path, "shard", 0,
                                "shard " + std::to_string(i + 1) + " given twice");
    }
    wall += p["wall_s"].get<double>();
    for (const json& r : p["runs"]) runs.push_back(r);
  }
  if (static_cast<long>(shards.size()) != count) {
    throw config::ConfigError(
        dirs.front() + "/partial.json", "shard", 0,
        "expected all " + std::to_string(count) + " shards, got " + std::to_string(shards.size()));
  }
  SuiteOptions m = o;
  m.quick = quick;
  m.study_file = study_file;
  const RobustnessStudy st = load_robustness_study(study_file);
  log("merge: " + std::to_string(runs.size()) + " runs of " + std::to_string(count) + " shards");
  write_robustness(m, st, runs, wall, start.start, log);
  return read_json(o.out_dir + "/summary.json");
}

}  // namespace gustguard::study
