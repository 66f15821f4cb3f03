#include "published.hpp"

#include <cstdlib>

#include "gustguard/config/data_dir.hpp"
#include "gustguard/config/reader.hpp"

namespace gustguard::study::detail {

using config::Range;

PublishedFigures load_published_figures(const std::string& path) {
  config::ConfigReader r(path);
  PublishedFigures p;
  p.file = path;
  p.open_loop_peak_pitch_deg =
      r.number("open_loop_peak_pitch_deg", std::nullopt, Range::positive());
  const Range pct = Range::closed(-1000.0, 100.0);  // a reduction of more than 100 % is an error
  for (const std::string& scheme : r.keys("reductions_pct")) {
    const std::string k = "reductions_pct." + scheme;
    p.reductions[scheme] = {r.number(k + ".plunge", std::nullopt, pct),
                            r.number(k + ".pitch", std::nullopt, pct)};
  }
  if (p.reductions.empty()) r.fail("reductions_pct", "a map of scheme: {plunge, pitch}");
  p.wbar_6p67hz = r.number("wbar.nmpc_6p67hz", std::nullopt, Range::positive());
  p.wbar_100hz = r.number("wbar.nmpc_100hz", std::nullopt, Range::positive());
  p.wbar_100hz_in_text = r.number("wbar.nmpc_100hz_in_text", std::nullopt, Range::positive());
  p.wbar_indi = r.number("wbar.indi_robust_nmpc", std::nullopt, Range::positive());
  p.reduction_100hz_vs_6p67hz_pct =
      r.number("wbar.reduction_100hz_vs_6p67hz_pct", std::nullopt, pct);
  p.reduction_indi_vs_100hz_pct = r.number("wbar.reduction_indi_vs_100hz_pct", std::nullopt, pct);
  const Range deg = Range::closed(0.0, 90.0);
  p.B_a1_6p67hz_deg = r.number("tightening.B_a1_at_nmpc_6p67hz_deg", std::nullopt, deg);
  p.bound1_6p67hz_deg = r.number("tightening.bound1_at_nmpc_6p67hz_deg", std::nullopt, deg);
  p.B_a2_100hz_deg = r.number("tightening.B_a2_at_nmpc_100hz_deg", std::nullopt, deg);
  p.bound2_100hz_deg = r.number("tightening.bound2_at_nmpc_100hz_deg", std::nullopt, deg);
  r.finish();
  return p;
}

PublishedFigures published_figures(const SuiteOptions& o) {
  return load_published_figures(o.published_figures.empty() ? default_published_figures_path()
                                                            : o.published_figures);
}

std::string default_published_figures_path() {
  return config::data_dir("reference", "GUSTGUARD_REFERENCE_DIR") + "/zhang_wang_2024.yaml";
}

}  // namespace gustguard::study::detail
