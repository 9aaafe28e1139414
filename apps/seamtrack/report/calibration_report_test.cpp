#include "calibration_report.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace seamtrack::report {
namespace {

namespace fs = std::filesystem;

class ReportFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("seamtrack-report-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  // Pixels of exactly `c`: the bars are drawn without anti-aliasing.
  static int pixels_of(const cv::Mat& img, Rgb c) {
    int n = 0;
    for (int r = 0; r < img.rows; ++r)
      for (int col = 0; col < img.cols; ++col)
        if (img.at<cv::Vec3b>(r, col) == cv::Vec3b(c.b, c.g, c.r)) ++n;
    return n;
  }

  fs::path dir_;
};

// Deterministic, roughly normal deviations (sum of uniforms), 12 points per pose.
std::vector<Eigen::Vector3d> spread(int poses, std::vector<int>& pose) {
  std::vector<Eigen::Vector3d> out;
  unsigned state = 12345;
  auto uniform = [&] {
    state = state * 1103515245u + 12345u;
    return double((state >> 8) & 0xffff) / 65535.0 - 0.5;
  };
  for (int p = 0; p < poses; ++p)
    for (int i = 0; i < 12; ++i) {
      Eigen::Vector3d d;
      for (int a = 0; a < 3; ++a) d[a] = 0.05 * (uniform() + uniform() + uniform());
      out.push_back(d);
      pose.push_back(p);
    }
  return out;
}

// X: 0.01, 0.03, 0.05; Y: 0.02 three times; Z: -0.1, 0, 0.4.
CalibrationReport three_points() {
  CalibrationReport r;
  r.title = "virtual-small-plate: cone-plate-small, 3 poses";
  r.created_utc = "2024-05-01T12:00:00Z";
  r.converged = true;
  r.termination_message = "relative DEV change 1.2e-05 below 0.0002";
  r.dev_mm = 0.1875;
  r.processing_s = 3.26;
  r.residuals_mm = {{0.01, 0.02, -0.1}, {0.03, 0.02, 0.0}, {0.05, 0.02, 0.4}};
  r.residual_pose = {0, 1, 2};
  r.parameters = {{"f_mm", 12.0, 12.05, 12.04, 0.002, false},
                  {"du_mm", 0.0055, 0.0055, std::nullopt, std::nullopt, true}};
  r.summary = {{"dev_mm", 0.1875}, {"converged", true}};
  return r;
}

TEST(AxisStatistics, GivesMeanSampleStdevMinAndMaxPerAxis) {
  const auto s = axis_statistics({{1, 2, -1}, {3, 2, 0}, {5, 2, 4}});
  EXPECT_DOUBLE_EQ(s[0].mean, 3);
  EXPECT_DOUBLE_EQ(s[0].stdev, 2);  // sqrt((4 + 0 + 4) / (3 - 1))
  EXPECT_DOUBLE_EQ(s[0].min, 1);
  EXPECT_DOUBLE_EQ(s[0].max, 5);
  EXPECT_DOUBLE_EQ(s[1].mean, 2);
  EXPECT_DOUBLE_EQ(s[1].stdev, 0);
  EXPECT_DOUBLE_EQ(s[2].mean, 1);
  EXPECT_DOUBLE_EQ(s[2].stdev, std::sqrt(7.0));  // sqrt((4 + 1 + 9) / 2)
  EXPECT_DOUBLE_EQ(s[2].min, -1);
  EXPECT_DOUBLE_EQ(s[2].max, 4);
}

TEST(AxisStatistics, OfOneValueHasZeroStdevAndOfNoneIsNaN) {
  const auto one = axis_statistics({{0.5, -0.25, 0}});
  EXPECT_DOUBLE_EQ(one[0].mean, 0.5);
  EXPECT_DOUBLE_EQ(one[1].min, -0.25);
  EXPECT_DOUBLE_EQ(one[2].stdev, 0);
  const auto none = axis_statistics({});
  for (const AxisStats& s : none) {
    EXPECT_TRUE(std::isnan(s.mean));
    EXPECT_TRUE(std::isnan(s.stdev));
  }
}

TEST(HistogramBinCount, FollowsFreedmanDiaconisWithinTenToSixty) {
  std::vector<double> uniform;
  for (int i = 0; i < 8000; ++i) uniform.push_back(i / 7999.0);
  // IQR 0.5, bin width 2 * 0.5 / cbrt(8000) = 0.05 over a range of 1.
  EXPECT_EQ(histogram_bin_count(uniform), 20);
  EXPECT_EQ(histogram_bin_count({0.1, 0.2, 0.3, 0.4, 0.5}), 10);  // FD gives 3
  std::vector<double> far = uniform;
  far.push_back(1000);  // one outlier a thousand ranges away
  EXPECT_EQ(histogram_bin_count(far), 60);
}

TEST(HistogramBinCount, UsesSquareRootWhenTheQuartilesCoincide) {
  std::vector<double> values(398, 0.0);
  values.push_back(1);
  values.push_back(-1);
  EXPECT_EQ(histogram_bin_count(values), 20);  // sqrt(400)
}

TEST_F(ReportFiles, HistogramDecodesToItsSizeWithBarsInTheAxisColour) {
  std::vector<int> pose;
  const auto deviations = spread(15, pose);
  std::vector<double> x;
  for (const auto& d : deviations) x.push_back(d.x());
  const fs::path file = dir_ / "histogram-x.png";
  ASSERT_TRUE(write_histogram_png(file, x, "X", kAxisColours[0]));
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 500);
  EXPECT_GT(pixels_of(img, kAxisColours[0]), 5000);
  EXPECT_EQ(pixels_of(img, kAxisColours[1]), 0);

  ASSERT_TRUE(write_histogram_png(file, x, "Y", kAxisColours[1], {640, 400}));
  const cv::Mat small = cv::imread(file.string(), cv::IMREAD_COLOR);
  EXPECT_EQ(small.cols, 640);
  EXPECT_EQ(small.rows, 400);
  EXPECT_GT(pixels_of(small, kAxisColours[1]), 3000);
}

TEST_F(ReportFiles, HistogramOfOneValueIsDrawn) {
  const fs::path file = dir_ / "one.png";
  ASSERT_TRUE(write_histogram_png(file, {0.125}, "Z", kAxisColours[2]));
  EXPECT_GT(pixels_of(cv::imread(file.string(), cv::IMREAD_COLOR), kAxisColours[2]), 1000);
}

TEST_F(ReportFiles, HistogramRefusesNoValuesNonFiniteValuesAndTinyFigures) {
  const fs::path file = dir_ / "h.png";
  Status empty = write_histogram_png(file, {}, "X", kAxisColours[0]);
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, ErrorCode::invalid_argument);
  EXPECT_FALSE(write_histogram_png(file, {0.1, NAN}, "X", kAxisColours[0]));
  Status tiny = write_histogram_png(file, {0.1}, "X", kAxisColours[0], {100, 80});
  ASSERT_FALSE(tiny);
  EXPECT_NE(tiny.error().message.find("100 x 80"), std::string::npos);
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(ReportFiles, PoseFigureWidensForManyPoses) {
  std::vector<int> pose;
  const auto deviations = spread(80, pose);
  const fs::path file = dir_ / "poses.png";
  ASSERT_TRUE(write_pose_deviation_png(file, deviations, pose));
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  EXPECT_EQ(img.rows, 500);
  EXPECT_GE(img.cols, 80 * 14);
  EXPECT_FALSE(write_pose_deviation_png(file, deviations, {1, 2}));
}

TEST_F(ReportFiles, HtmlHoldsTheFigureFiveTableWithFourDecimals) {
  auto written = write_calibration_report(dir_, three_points());
  ASSERT_TRUE(written) << written.error().what();
  const std::string html = read(dir_ / "report.html");
  EXPECT_NE(html.find("<tr><th>mean</th><td>0.0300</td><td>0.0200</td><td>0.1000</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><th>stdev</th><td>0.0200</td><td>0.0000</td><td>0.2646</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><th>min</th><td>0.0100</td><td>0.0200</td><td>-0.1000</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><th>max</th><td>0.0500</td><td>0.0200</td><td>0.4000</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("class=\"verdict ok\"><strong>Converged</strong>"), std::string::npos);
  EXPECT_NE(html.find("DEV 0.1875 mm over 3 reference points in 3 poses, 3.3 s"),
            std::string::npos);
}

TEST_F(ReportFiles, HtmlParameterTableShowsChangeErrorAndFixed) {
  ASSERT_TRUE(write_calibration_report(dir_, three_points()));
  const std::string html = read(dir_ / "report.html");
  EXPECT_NE(html.find("<tr><th>f_mm</th><td>12</td><td>12.05</td><td>+0.05</td><td>0.002</td>"
                      "<td>12.04</td><td>+0.01</td><td></td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr class=\"fixed\"><th>du_mm</th><td>0.0055</td><td>0.0055</td>"
                      "<td>&mdash;</td><td>&mdash;</td><td>&mdash;</td><td>&mdash;</td>"
                      "<td>fixed</td></tr>"),
            std::string::npos);
}

TEST_F(ReportFiles, HtmlEscapesEveryString) {
  CalibrationReport r = three_points();
  r.warnings = {"<script>alert('x')</script>"};
  r.title = "plate \"A\" & B";
  r.summary["note"] = "<b>bold</b>";
  ASSERT_TRUE(write_calibration_report(dir_, r));
  const std::string html = read(dir_ / "report.html");
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("<li>&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;</li>"),
            std::string::npos);
  EXPECT_NE(html.find("plate &quot;A&quot; &amp; B"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold"), std::string::npos);
  EXPECT_NE(html.find("&quot;note&quot;: &quot;&lt;b&gt;bold&lt;/b&gt;&quot;"), std::string::npos);
}

TEST_F(ReportFiles, HtmlReferencesEveryWrittenFigureAndOnlyFiguresOnDisk) {
  std::vector<int> pose;
  CalibrationReport r = three_points();
  r.residuals_mm = spread(15, pose);
  r.residual_pose = pose;
  auto written = write_calibration_report(dir_, r);
  ASSERT_TRUE(written) << written.error().what();
  ASSERT_EQ(written->size(), 5u);
  EXPECT_EQ(written->back(), dir_ / "report.html");
  const std::string html = read(dir_ / "report.html");
  int figures = 0;
  for (const fs::path& file : *written) {
    EXPECT_TRUE(fs::exists(file)) << file;
    if (file.extension() == ".png") {
      ++figures;
      EXPECT_NE(html.find("src=\"" + file.filename().string() + "\""), std::string::npos) << file;
    }
  }
  EXPECT_EQ(figures, 4);
  for (std::size_t at = html.find("src=\""); at != std::string::npos;
       at = html.find("src=\"", at + 1)) {
    const std::size_t begin = at + 5, end = html.find('"', begin);
    EXPECT_TRUE(fs::exists(dir_ / html.substr(begin, end - begin)))
        << html.substr(begin, end - begin);
  }
}

TEST_F(ReportFiles, HtmlShowsOptionalSectionsOnlyWhenGiven) {
  CalibrationReport r = three_points();
  ASSERT_TRUE(write_calibration_report(dir_, r));
  std::string html = read(dir_ / "report.html");
  EXPECT_EQ(html.find("Hold-out"), std::string::npos);
  EXPECT_EQ(html.find(".ply"), std::string::npos);

  r.converged = false;
  r.holdout_rms_mm = Eigen::Vector3d(0.03, 0.04, 0.12);
  r.plate_ply = "plate.ply";
  r.rejected = {"hole (3, -2) in scan 7: 0.41 mm"};
  r.correlations = {{"f_mm", "l_mm", 0.9871}};
  ASSERT_TRUE(write_calibration_report(dir_, r));
  html = read(dir_ / "report.html");
  EXPECT_NE(html.find("class=\"verdict fail\"><strong>Not converged</strong>"), std::string::npos);
  EXPECT_NE(html.find("<td>0.0300</td><td>0.0400</td><td>0.1200</td><td>0.1300</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<a href=\"plate.ply\">"), std::string::npos);
  EXPECT_NE(html.find("<li>hole (3, -2) in scan 7: 0.41 mm</li>"), std::string::npos);
  EXPECT_NE(html.find("<th>f_mm</th><th>l_mm</th><td>0.987</td>"), std::string::npos);
}

TEST_F(ReportFiles, ReportWithoutResidualsFailsAndWritesNothing) {
  CalibrationReport r = three_points();
  r.residuals_mm.clear();
  r.residual_pose.clear();
  const fs::path dir = dir_ / "out";
  auto written = write_calibration_report(dir, r);
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(written.error().message.find("residuals_mm is empty"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(ReportFiles, ReportRefusesMismatchedPosesNonFiniteResidualsAndAbsolutePly) {
  CalibrationReport r = three_points();
  r.residual_pose.pop_back();
  EXPECT_NE(validate(r).error().message.find("residual_pose has 2 entries and residuals_mm 3"),
            std::string::npos);
  r = three_points();
  r.residuals_mm[1].y() = NAN;
  EXPECT_NE(validate(r).error().message.find("residuals_mm[1] (pose 1)"), std::string::npos);
  r = three_points();
  r.plate_ply = "/tmp/plate.ply";
  EXPECT_FALSE(validate(r));
  EXPECT_TRUE(validate(three_points()));
  EXPECT_FALSE(write_calibration_report(dir_ / "out", r));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

}  // namespace
}  // namespace seamtrack::report
