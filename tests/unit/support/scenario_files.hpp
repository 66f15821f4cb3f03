#pragma once
// A test's scenario files in a directory of its own, and the check that load_scenario refuses
// one naming the file, the key, its line and what was expected (tests/unit/scenario:
// test_bad_input_files.cpp, test_preview_validation.cpp, test_scenario_keys.cpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gustguard/config/reader.hpp"
#include "gustguard/scenario/scenario.hpp"

class ScenarioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("gg_" + std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) + "_" +
            info->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string write(const std::string& text) { return write("s.yaml", text); }

  // Expects load_scenario to refuse the text naming `key` at `line` (0: any) with `expected` in
  // the message.
  void expect_refused(const std::string& text, const std::string& key, int line,
                      const std::string& expected) {
    const std::string path = write("s.yaml", text);
    try {
      gustguard::scenario::load_scenario(path);
      FAIL() << "accepted:\n" << text;
    } catch (const gustguard::config::ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), path);
      EXPECT_EQ(e.key(), key) << msg;
      if (line > 0) {
        EXPECT_EQ(e.line(), line) << msg;
      }
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find("'" + key + "'"), std::string::npos) << msg;
      EXPECT_NE(msg.find(expected), std::string::npos) << msg;
    }
  }
  void expect_refused(const std::string& text, const std::string& key,
                      const std::string& expected) {
    expect_refused(text, key, 0, expected);
  }

  std::filesystem::path dir_;
};
