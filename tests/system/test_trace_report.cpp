// tests/system/trace_report.py (the reader of trace_realtime.sh's ftrace runs) against a run
// made up by trace_report_selftest.py, whose late periods, hops and late plan are known.
#include <gtest/gtest.h>

#include "system_helpers.hpp"

using namespace gg_system;

TEST(TraceReport, FindsWhereAMadeUpRunLostItsTime) {
  std::string out;
  const int rc = run("python3 " + source_path("tests/system/trace_report_selftest.py"), &out);
  EXPECT_EQ(rc, 0) << out;
}
