#pragma once
/// @file
/// Access to the third-party Kinect clouds in ../shared/data/real (see its
/// README). Tests call AFFMAP_REQUIRE_REAL_DATA() first: it skips, saying
/// why, when the folder is absent.

#include <cstdint>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace affmap::engine::perception::testing {

inline std::string real_data(const std::string& relative) {
  return std::string(AFFMAP_SHARED_DATA_DIR) + "/" + relative;
}

inline bool real_data_present() {
  return std::filesystem::is_directory(AFFMAP_SHARED_DATA_DIR "/mosd");
}

/// mOSD labels: 0 missing, 1–9 table, 20–29 first object, 30–39 second, ...
/// The object of a label: 0 (missing), 1 (table) or the decade (20, 30, ...).
inline std::uint32_t mosd_object(std::uint32_t label) {
  if (label == 0) return 0;
  if (label < 10) return 1;
  return label / 10 * 10;
}

}  // namespace affmap::engine::perception::testing

#define AFFMAP_REQUIRE_REAL_DATA()                                                        \
  do {                                                                                   \
    if (!::affmap::engine::perception::testing::real_data_present())                     \
      GTEST_SKIP() << "real Kinect data absent: " AFFMAP_SHARED_DATA_DIR                 \
                      " (a checkout outside the shared setup)";                          \
  } while (false)
