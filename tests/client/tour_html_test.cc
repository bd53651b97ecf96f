#include "client/tour_html.h"

#include <cmath>
#include <string>
#include <utility>

#include <gmock/gmock.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "absl/strings/escaping.h"
#include "client/svg_plot.h"
#include "server/job.h"

namespace taskseq::client {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

// A planar 2-link arm (links of 1 m), one box, two tasks; one id spells markup.
v1::SolveJob PlanarJob() {
  v1::SolveJob job;
  const auto parsed = google::protobuf::util::JsonStringToMessage(R"({
    "name": "a<b",
    "robot": {"planar": {"linkLengths": [1.0, 1.0]}},
    "obstacles": [{"box2d": {"min": [1.5, 1.5], "max": [2.0, 2.0]}}],
    "tasks": [{"id": "t0", "pose": {"position": {"x": 1.2, "y": 0.3}}},
              {"id": "t</script>1", "pose": {"position": {"x": -0.4, "y": 1.1}}}]})",
                                                                  &job);
  EXPECT_TRUE(parsed.ok()) << parsed;
  return job;
}

// `job` as the CLI builds it to draw it.
server::LoadedJob Loaded(const v1::SolveJob& job) {
  absl::StatusOr<server::LoadedJob> loaded = server::LoadJob(job);
  EXPECT_TRUE(loaded.ok()) << loaded.status();
  return *std::move(loaded);
}

v1::JointVector Q(double a, double b) {
  v1::JointVector q;
  q.add_values(a);
  q.add_values(b);
  return q;
}

// A closed tour of two stops, each leg a straight path in `pieces` steps of `a_step` on joint 1.
v1::SolveResult TwoStopTour(double a_step, int pieces) {
  v1::SolveResult result;
  result.set_name("a<b");
  result.set_cost(2 * a_step * pieces);
  for (const char* id : {"t0", "t</script>1"}) result.add_stops()->set_task_id(id);
  *result.mutable_stops(0)->mutable_q() = Q(0, 0.5);
  *result.mutable_stops(1)->mutable_q() = Q(a_step * pieces, 0.5);
  for (int l = 0; l < 2; ++l) {
    v1::TourLeg* leg = result.add_legs();
    leg->set_from(l);
    leg->set_to(1 - l);
    for (int k = 0; k <= pieces; ++k) {
      const double a = a_step * (l == 0 ? k : pieces - k);
      *leg->add_path() = Q(a, 0.5);
    }
  }
  return result;
}

// The page's data: the JSON between the tour-data element's tags.
json DataOf(const std::string& page) {
  const std::string open = R"(<script type="application/json" id="tour-data">)";
  const size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const size_t end = page.find("</script>", begin);
  return json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

template <typename T>
std::vector<T> Decoded(const json& base64) {
  std::string bytes;
  EXPECT_TRUE(absl::Base64Unescape(base64.get<std::string>(), &bytes));
  std::vector<T> values(bytes.size() / sizeof(T));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
  return values;
}

TEST(TourHtmlTest, ThePageHoldsTheCellTheTourAndTheScripts) {
  const auto page = TourHtml(Loaded(PlanarJob()), TwoStopTour(0.01, 100));
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_THAT(*page, HasSubstr("<title>a&lt;b: taskseq tour</title>"));
  EXPECT_THAT(*page, HasSubstr("REVISION=\"111\""));  // Debian's three.js, inlined
  EXPECT_THAT(*page, HasSubstr("THREE.OrbitControls"));
  EXPECT_THAT(*page, Not(HasSubstr("%%tour-data%%")));
  const json data = DataOf(*page);  // the markup in the id does not end the element early
  EXPECT_EQ(data["name"], "a<b");
  EXPECT_TRUE(data["planar"]);
  EXPECT_EQ(data["links"], 3);
  EXPECT_EQ(data["robot"].size(), 2u);
  EXPECT_EQ(data["obstacles"].size(), 1u);
  ASSERT_EQ(data["tasks"].size(), 2u);
  EXPECT_EQ(data["tasks"][1]["id"], "t</script>1");
  EXPECT_EQ(data["stops"][1], "t</script>1");
  EXPECT_EQ(data["joints"].size(), 2u);

  // 2 rad of travel at 0.02 rad a frame: 101 frames, the two legs back to back.
  const int count = data["frames"]["count"];
  EXPECT_EQ(count, 101);
  EXPECT_EQ(data["legs"][0]["begin"], 0);
  EXPECT_EQ(data["legs"][0]["end"], data["legs"][1]["begin"]);
  EXPECT_EQ(data["legs"][1]["end"], count);
  const auto q = Decoded<float>(data["frames"]["q"]);
  const auto links = Decoded<float>(data["frames"]["links"]);
  const auto tcp = Decoded<float>(data["frames"]["tcp"]);
  const auto leg = Decoded<int32_t>(data["frames"]["leg"]);
  ASSERT_EQ(q.size(), 2u * count);
  ASSERT_EQ(links.size(), 12u * 3 * count);
  ASSERT_EQ(tcp.size(), 3u * count);
  ASSERT_EQ(leg.size(), static_cast<size_t>(count));
  for (int f = 1; f < count; ++f) {
    EXPECT_LE(std::abs(q[2 * f] - q[2 * (f - 1)]), 0.02 + 1e-6) << f;
    EXPECT_GE(leg[f], leg[f - 1]) << f;
  }
  // The tool at the first frame, q = (0, 0.5): two unit links.
  EXPECT_NEAR(tcp[0], 1 + std::cos(0.5), 1e-5);
  EXPECT_NEAR(tcp[1], std::sin(0.5), 1e-5);
}

TEST(TourHtmlTest, ALongTourIsSampledToTheFrameBound) {
  const auto page = TourHtml(Loaded(PlanarJob()), TwoStopTour(1.0, 2000));  // 4000 rad of travel
  ASSERT_TRUE(page.ok()) << page.status();
  const json data = DataOf(*page);
  EXPECT_EQ(data["frames"]["count"], kMaxTourFrames);
  EXPECT_EQ(data["legs"][1]["end"], kMaxTourFrames);
}

TEST(TourHtmlTest, JointVectorsOfTheWrongSizeAreLeftOut) {
  v1::SolveResult result = TwoStopTour(0.01, 100);
  result.mutable_legs(0)->mutable_path(3)->add_values(7.0);  // 3 values for 2 joints
  result.mutable_legs(1)->clear_path();                      // drawn from its stops
  const auto page = TourHtml(Loaded(PlanarJob()), result);
  ASSERT_TRUE(page.ok()) << page.status();
  const json data = DataOf(*page);
  EXPECT_GT(data["frames"]["count"], 100);
  EXPECT_EQ(data["legs"][1]["end"], data["frames"]["count"]);
}

TEST(SvgPlotTest, NamesAreEscaped) {
  const auto svg = PlotSvg(Loaded(PlanarJob()), TwoStopTour(0.01, 100));
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_THAT(*svg, HasSubstr(">a&lt;b: taskseq, cost 2.000 rad, 2 tasks reached"));
  EXPECT_THAT(*svg, HasSubstr(">t&lt;/script&gt;1</text>"));
  EXPECT_THAT(*svg, Not(HasSubstr("t</script>1")));
}

}  // namespace
}  // namespace taskseq::client
