#pragma once
// The suites' report.md, written from their summary.json alone (and the paper's published
// figures beside them). Internal to libs/study.
#include <nlohmann/json.hpp>
#include <string>

#include "gustguard/study/suite.hpp"
#include "published.hpp"

namespace gustguard::study::detail {

// `gust_frequency_hz`: the comparison gust's frequency (the summary has its amplitude only).
std::string paper_report(const nlohmann::json& summary, const SuiteOptions& o,
                         double gust_frequency_hz, const PublishedFigures& pub);
std::string authority_report(const nlohmann::json& summary, const PublishedFigures& pub);
std::string gustmap_report(const nlohmann::json& summary, const SuiteOptions& o);
std::string bounds_report(const nlohmann::json& summary);

}  // namespace gustguard::study::detail
