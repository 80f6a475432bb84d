// CsvFile's field-by-field rows are printf's: Num(v, n) is %.ng, Int(v) is %d.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "dronegame/io/json.h"
#include "dronegame/io/run_output.h"

namespace dronegame {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CsvFile, FieldsAreFormattedAsPrintfWould) {
  const std::string path = ::testing::TempDir() + "/csv_test_" + std::to_string(::getpid()) + ".csv";
  std::vector<double> values = {0.0, -0.0, 1.0, -1.5, 0.1, 1e-300, 5e-324, 1e300, 123456789012.0,
                                 0.30000000000000004, std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN(),
                                 -std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::signaling_NaN(),
                                 std::numeric_limits<double>::denorm_min(), 40.0,
                                 39.900000000000006, 9.5, 0.95, 99999.5};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-20, 20);
  for (int q = 0; q < 2000; ++q) values.push_back(std::ldexp(mantissa(rng), exponent(rng)));
  std::string want = "h\n";
  {
    CsvFile csv;
    csv.Open(path, "h");
    for (double v : values) {
      for (int precision : {1, 6, 10, 12, 17}) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "%d,%.*g,%d\n", precision, precision, v, -precision);
        want += buf;
        csv.Int(precision);
        csv.Num(v, precision);
        csv.Int(-precision);
        csv.EndRow();
      }
    }
    csv.Commit();
    csv.Close();
  }
  EXPECT_EQ(Slurp(path), want);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace dronegame

namespace dronegame {
namespace {

// A summary's instants are the logs' (trajectories.csv writes time_s as %.10g): a drone lost at
// step 61 of 0.1 s is at 6.1 in both, so that they join exactly.
TEST(AsLoggedTime, IsTheInstantTheCsvLogsWrite) {
  EXPECT_EQ(AsLoggedTime(61 * 0.1), 6.1);
  EXPECT_EQ(AsLoggedTime(117 * 0.1), 11.7);
  EXPECT_EQ(AsLoggedTime(0.0), 0.0);
  EXPECT_TRUE(std::isnan(AsLoggedTime(std::nan(""))));
  // Against what trajectories.csv's writer writes (CsvFile::Num(t, 10), output_sinks.cc), read
  // back as a reader of the CSV reads it.
  const std::string path = ::testing::TempDir() + "/csv_test_times_" + std::to_string(::getpid()) + ".csv";
  std::vector<double> times;
  for (int step = 0; step < 5000; ++step) {
    for (const double period : {0.1, 0.05, 0.3, 0.25}) times.push_back(step * period);
  }
  {
    CsvFile csv;
    csv.Open(path, "time_s");
    for (const double t : times) {
      csv.Num(t, 10);
      csv.EndRow();
    }
    csv.Commit();
    csv.Close();
  }
  std::istringstream lines(Slurp(path));
  std::string line;
  std::getline(lines, line);  // (the header)
  for (const double t : times) {
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(AsLoggedTime(t), std::strtod(line.c_str(), nullptr)) << t << " logged as " << line;
    EXPECT_NEAR(AsLoggedTime(t), t, 1e-9 * std::max(1.0, t));
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace dronegame
