// Sky maps, gain maps, SVG figures and the HTML report: values against evaluate,
// well-formedness with a real XML/HTML parser (libxml2), and the pictures' content.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <libxml/HTMLparser.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <nlohmann/json.hpp>

#include "source_path.hpp"
#include "stplace/app/figures.hpp"
#include "stplace/core/error.hpp"
#include "stplace/output/drawing.hpp"
#include "stplace/output/figures.hpp"
#include "stplace/output/study_report.hpp"
#include "stplace/simulation/simulation.hpp"
#include "stplace/simulation/skymap.hpp"

using namespace stplace;
using nlohmann::json;

namespace {

json small_problem() {
  return json::parse(R"({
    "name": "figure test",
    "orbit": {"perigee_altitude_km": 500, "inclination_deg": "sso", "ltan_h": 10.5},
    "simulation": {"duration_s": 21600, "step_s": 30, "replications": 3, "seed": 2},
    "attitude": {"imaging": {"max_off_nadir_deg": 40, "retarget_interval_s": 60}},
    "trackers": [
      {"name": "A", "az_deg": -90, "el_deg": 30, "sun_exclusion_deg": 40, "earth_exclusion_deg": 25,
       "region": {"outer": [[-170, 0], [-10, 0], [-10, 75], [-170, 75]],
                  "holes": [[[-100, 1], [-80, 1], [-80, 15], [-100, 15]]]}},
      {"name": "B", "az_deg": -30, "el_deg": 45},
      {"name": "C", "az_deg": 170, "el_deg": 20, "region": {"outer": [[150, 0], [200, 0], [200, 50], [150, 50]]}}
    ],
    "objective": {"mean_t_rel": 1, "at_least_2": 1},
    "optimizer": {"max_evals": 60, "starts": 2}
  })");
}

// A parsed XML document, freed on exit.
struct Xml {
  xmlDocPtr doc = nullptr;
  explicit Xml(const std::string& text, bool html = false) {
    doc = html ? htmlReadMemory(text.data(), static_cast<int>(text.size()), nullptr, "utf-8",
                                HTML_PARSE_NONET | HTML_PARSE_NOERROR | HTML_PARSE_NOWARNING)
               : xmlReadMemory(text.data(), static_cast<int>(text.size()), nullptr, nullptr,
                               XML_PARSE_NONET | XML_PARSE_NOWARNING);
  }
  ~Xml() { xmlFreeDoc(doc); }
  // Attribute values of every node matching an XPath (namespace-free local names).
  std::vector<std::map<std::string, std::string>> nodes(const std::string& xpath) const {
    std::vector<std::map<std::string, std::string>> out;
    xmlXPathContextPtr ctx = xmlXPathNewContext(doc);
    xmlXPathObjectPtr r =
        xmlXPathEvalExpression(reinterpret_cast<const xmlChar*>(xpath.c_str()), ctx);
    if (r && r->nodesetval)
      for (int i = 0; i < r->nodesetval->nodeNr; ++i) {
        std::map<std::string, std::string> attributes;
        for (xmlAttrPtr a = r->nodesetval->nodeTab[i]->properties; a; a = a->next) {
          xmlChar* v = xmlNodeListGetString(doc, a->children, 1);
          attributes[reinterpret_cast<const char*>(a->name)] =
              v ? reinterpret_cast<const char*>(v) : "";
          xmlFree(v);
        }
        xmlChar* content = xmlNodeGetContent(r->nodesetval->nodeTab[i]);
        attributes["#text"] = content ? reinterpret_cast<const char*>(content) : "";
        xmlFree(content);
        out.push_back(attributes);
      }
    xmlXPathFreeObject(r);
    xmlXPathFreeContext(ctx);
    return out;
  }
};

std::vector<std::pair<double, double>> points_of(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  std::stringstream s(text);
  std::string pair;
  while (s >> pair) {
    const auto comma = pair.find(',');
    out.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return out;
}

}  // namespace

TEST(SkyMap, EveryGridValueIsExactlyWhatEvaluateGives) {
  const Problem p = load_problem(small_problem());
  SkyMapRequest q;
  q.tracker = 0;
  q.grid_deg = 30;
  const SkyMap map = compute_sky_map(p.flight, p.tracker_list(), q, 2);
  // docs/problem-files.md grid: az -180, -150, ... below 180; el -90 ... 90 included.
  ASSERT_EQ(map.az_deg.size(), 12u);
  EXPECT_EQ(map.az_deg.front(), -180);
  EXPECT_EQ(map.az_deg.back(), 150);
  ASSERT_EQ(map.el_deg.size(), 7u);
  EXPECT_EQ(map.el_deg.back(), 90);
  for (std::size_t i = 0; i < map.az_deg.size(); i += 3)
    for (std::size_t j = 0; j < map.el_deg.size(); ++j) {
      json doc = small_problem();
      doc["trackers"] = json::array({doc["trackers"][0]});
      doc["objective"] = {{"mean_t_rel", 1}};
      doc["trackers"][0].erase("region");  // a region matters only to optimize
      doc["trackers"][0]["az_deg"] = map.az_deg[i];
      doc["trackers"][0]["el_deg"] = map.el_deg[j];
      const Problem one = load_problem(doc);
      const Evaluation ev = evaluate_placement(one.flight, one.tracker_list(), one.objective, 1);
      EXPECT_EQ(map.at(map.t_rel, i, j), ev.trackers[0].t_rel.mean)
          << map.az_deg[i] << " " << map.el_deg[j];
      EXPECT_EQ(map.at(map.sun_blinded, i, j), ev.trackers[0].sun_blinded.mean);
      EXPECT_EQ(map.at(map.earth_blocked, i, j), ev.trackers[0].earth_blocked.mean);
    }
}

TEST(SkyMap, GainIsTheRiseOfAtLeastTwo) {
  const Problem p = load_problem(small_problem());
  SkyMapRequest q;
  q.tracker = 0;
  q.grid_deg = 45;
  q.gain_term = ObjectiveTerm{ObjectiveTerm::Kind::at_least, 2, 1.0};
  const SkyMap map = compute_sky_map(p.flight, p.tracker_list(), q, 2);
  // The others alone (B and C), and the three with A moved to each sampled direction.
  json others = small_problem();
  others["trackers"].erase(0);
  const Problem po = load_problem(others);
  const double without =
      evaluate_placement(po.flight, po.tracker_list(), po.objective, 1).at_least[1].mean;
  EXPECT_EQ(map.gain_baseline, without);
  for (std::size_t i = 0; i < map.az_deg.size(); i += 2)
    for (std::size_t j = 1; j < map.el_deg.size(); j += 2) {
      json doc = small_problem();
      doc["trackers"][0]["az_deg"] = map.az_deg[i];
      doc["trackers"][0]["el_deg"] = map.el_deg[j];
      doc["trackers"][0].erase("region");
      const Problem pw = load_problem(doc);
      const double with =
          evaluate_placement(pw.flight, pw.tracker_list(), pw.objective, 1).at_least[1].mean;
      EXPECT_NEAR(map.at(map.gain, i, j), with - without, 1e-15);
      EXPECT_GE(map.at(map.gain, i, j), 0.0);
    }
}

TEST(Figures, OutageDurationsAgreeWithEvaluatesOutageCounts) {
  // Two independent counts of the same runs (the histogram's, and JointCounter's), over
  // 4320 steps a replication: runs cross the 1024-step tiles both stream in. Also with
  // slews, a rate limit and re-acquisition: the outages of the delivering steps.
  for (bool delivery : {false, true}) {
    json doc = small_problem();
    doc["simulation"]["step_s"] = 5;
    if (delivery) {
      doc["attitude"]["slew"] = {{"max_rate_deg_s", 2}, {"max_accel_deg_s2", 0.5}};
      doc["trackers"][0]["max_rate_deg_s"] = 1;
      doc["trackers"][1]["reacquisition_s"] = 20;
    }
    const Problem p = load_problem(doc);
    const Evaluation ev = evaluate_placement(p.flight, p.tracker_list(), p.objective, 2);
    const std::vector<std::vector<double>> d = outage_durations(p, 3, 2);
    ASSERT_EQ(d.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const Evaluation::Outage& o = ev.outages[i];
      ASSERT_EQ(d[i].size(), o.count) << "m = " << i + 1;
      if (o.count == 0) continue;
      double total = 0, longest = 0;
      for (double x : d[i]) total += x, longest = std::max(longest, x);
      EXPECT_EQ(longest, o.longest_s);
      EXPECT_NEAR(total / static_cast<double>(o.count), o.mean_s, 1e-9);
    }
    EXPECT_GT(ev.outages[2].count, 10u);  // a test with runs to compare
    EXPECT_GT(ev.outages[2].longest_s, 5.0);
  }
}

TEST(SkyMap, BadRequestsAreInputErrors) {
  const Problem p = load_problem(small_problem());
  SkyMapRequest q;
  q.grid_deg = 0;
  EXPECT_THROW(compute_sky_map(p.flight, p.tracker_list(), q, 1), InputError);
  q.grid_deg = 0.01;  // 36000 x 18001 directions
  EXPECT_THROW(compute_sky_map(p.flight, p.tracker_list(), q, 1), InputError);
  q.grid_deg = 10;
  q.el_min_deg = 20;
  q.el_max_deg = 10;
  EXPECT_THROW(compute_sky_map(p.flight, p.tracker_list(), q, 1), InputError);
}

TEST(Figures, SkyMapSvgIsWellFormedAndShowsTheRegionAndMarkersWhereTheyAre) {
  const Problem p = load_problem(small_problem());
  SkyMapRequest q;
  q.grid_deg = 10;
  const SkyMap map = compute_sky_map(p.flight, p.tracker_list(), q, 2);
  const std::string svg = sky_map_svg(p, map, 0, "t_rel", {0.5, 0.9});
  const Xml xml(svg);
  ASSERT_NE(xml.doc, nullptr) << "not well-formed XML";
  // Markers: one per tracker, at its az/el; pixel positions an affine map of az/el.
  const auto markers = xml.nodes("//*[local-name()='g'][@class='marker']");
  ASSERT_EQ(markers.size(), 3u);
  const auto circles =
      xml.nodes("//*[local-name()='g'][@class='marker']/*[local-name()='circle'][last()]");
  ASSERT_EQ(circles.size(), 3u);
  const double expected_az[] = {-90, -30, 170}, expected_el[] = {30, 45, 20};
  std::vector<double> ax, ay, px, py;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::stod(markers[i].at("data-az")), expected_az[i], 1e-2);
    EXPECT_NEAR(std::stod(markers[i].at("data-el")), expected_el[i], 1e-2);
    ax.push_back(expected_az[i]);
    ay.push_back(expected_el[i]);
    px.push_back(std::stod(circles[i].at("cx")));
    py.push_back(std::stod(circles[i].at("cy")));
  }
  // Scale and offset from markers 0 and 1 (x from az, y from el), checked on marker 2.
  const double sx = (px[1] - px[0]) / (ax[1] - ax[0]), ox = px[0] - sx * ax[0];
  const double sy = (py[1] - py[0]) / (ay[1] - ay[0]), oy = py[0] - sy * ay[0];
  EXPECT_GT(sx, 0);
  EXPECT_LT(sy, 0);  // elevation grows upwards
  EXPECT_NEAR(px[2], sx * ax[2] + ox, 0.02);
  EXPECT_NEAR(py[2], sy * ay[2] + oy, 0.02);
  // The region's outer ring and its hole, drawn with the same map (the unshifted copy).
  const auto polygons = xml.nodes("//*[local-name()='polygon'][@class='region']");
  ASSERT_EQ(polygons.size(), 6u);  // outer + hole, each at az - 360, az, az + 360
  const auto outer = points_of(polygons[1].at("points"));
  const auto& ring = p.trackers[0].region->polygons()[0].outer;
  ASSERT_EQ(outer.size(), ring.size());
  for (std::size_t k = 0; k < ring.size(); ++k) {
    EXPECT_NEAR(outer[k].first, sx * ring[k][0] + ox, 0.02);
    EXPECT_NEAR(outer[k].second, sy * ring[k][1] + oy, 0.02);
  }
  const auto hole = points_of(polygons[4].at("points"));
  EXPECT_NEAR(hole[0].first, sx * p.trackers[0].region->polygons()[0].holes[0][0][0] + ox, 0.02);
  // Contours at the requested levels, a colour bar, axis labels with units.
  EXPECT_EQ(xml.nodes("//*[local-name()='path'][@class='contour']").size(), 2u);
  EXPECT_NE(svg.find("azimuth (deg"), std::string::npos);
  EXPECT_NE(svg.find("colour-scale"), std::string::npos);
}

TEST(Figures, TimelineHasOneRowPerTrackerPlusModeAndEclipse) {
  const Problem p = load_problem(small_problem());
  const Xml xml(timeline_strip(p, 3 * 5677.0));
  ASSERT_NE(xml.doc, nullptr);
  const auto rows = xml.nodes("//*[local-name()='g'][@class='row']");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].at("data-label"), "attitude mode");
  EXPECT_EQ(rows[2].at("data-label"), "A");
  EXPECT_GT(xml.nodes("//*[local-name()='g'][@class='row'][3]/*[local-name()='rect']").size(), 3u);
}

TEST(Figures, ReportIsWellFormedHtmlWithEverySection) {
  const Problem p = load_problem(small_problem());
  const StudyResult st = optimize_placement(p, 2);
  json result = study_json(st);
  const std::string html = study_report(result, 2);
  const Xml doc(html, true);
  ASSERT_NE(doc.doc, nullptr);
  std::vector<std::string> sections;
  for (const auto& h2 : doc.nodes("//h2")) sections.push_back(h2.at("#text"));
  // The 3-D view's section where Debian's three.js is installed (scripts/deps installs it).
  std::vector<std::string> expected = {"Problem", "The Sun in body axes", "Result", "Sky maps",
                                       "Timeline"};
  if (std::ifstream("/usr/share/javascript/three/three.min.js")) expected.push_back("3-D view");
  expected.insert(expected.end(), {"Convergence", "Outages"});
  EXPECT_EQ(sections, expected);
  // Two distinct exclusion/region sets among the free trackers (A; B and C differ) and a
  // gain map for each of the three, plus timeline, convergence, outages.
  EXPECT_GE(doc.nodes("//svg").size(), 3u + 3u + 3u);
  // Nothing fetched, nothing run by the report itself: the 3-D view runs in a sandboxed
  // frame of its own, its page an attribute.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // Each inline SVG is well-formed XML on its own.
  std::size_t at = 0;
  int figures = 0;
  while ((at = html.find("<svg", at)) != std::string::npos) {
    const std::size_t end = html.find("</svg>", at);
    ASSERT_NE(end, std::string::npos);
    const Xml svg(html.substr(at, end + 6 - at));
    EXPECT_NE(svg.doc, nullptr) << "figure " << figures;
    ++figures;
    at = end;
  }
  EXPECT_GE(figures, 9);
  // From the saved JSON alone (the `report` command): the same page.
  EXPECT_EQ(study_report(json::parse(result.dump()), 1), html);
}

// The spacecraft drawing (issue 16): well-formed, every triangle in each of the four
// views, each head's two cones, and each boresight drawn along its projection: from the
// zenith (-Z_B, +X_B up, +Y_B right) a boresight (x, y, z) points along (y, -x) on the
// screen (SVG's y grows downwards).
TEST(Figures, TheSpacecraftDrawingShowsTheMeshConesAndBoresights) {
  const std::string file = stplace::testing::source_path("problems/smallsat_structure.json");
  std::ifstream in(file);
  const Problem p =
      load_problem(nlohmann::json::parse(in), {}, stplace::testing::source_path("problems"));
  const std::string svg = draw_spacecraft(p);
  const Xml xml(svg);
  ASSERT_NE(xml.doc, nullptr) << "not well-formed XML";
  EXPECT_EQ(xml.nodes("//*[local-name()='polygon'][@class='face']").size(),
            4 * p.spacecraft->structure->triangle_count());
  EXPECT_EQ(xml.nodes("//*[local-name()='polygon'][@class='fov']").size(), 4 * 3u);
  EXPECT_EQ(xml.nodes("//*[local-name()='polygon'][@class='clearance']").size(), 4 * 3u);
  const auto lines = xml.nodes("//*[local-name()='line'][@class='boresight'][@data-view='2']");
  ASSERT_EQ(lines.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) {
    const Vec3 e = p.trackers[t].tracker.boresight_B;
    const double dx = std::stod(lines[t].at("x2")) - std::stod(lines[t].at("x1"));
    const double dy = std::stod(lines[t].at("y2")) - std::stod(lines[t].at("y1"));
    const double d = std::remainder(std::atan2(dy, dx) - std::atan2(-e.x, e.y), 2 * kPi);
    EXPECT_NEAR(d, 0.0, 0.02) << t;  // the same direction, the +-180 deg seam aside
  }
  EXPECT_NE(svg.find("ST3: OBSTRUCTED"), std::string::npos);
  Problem plain = p;
  plain.spacecraft.reset();
  EXPECT_THROW(draw_spacecraft(plain), InputError);
}

// Ticks read differently from their neighbours however narrow the range (issue 35: a
// convergence chart over 1.985..1.995 labelled two ticks 1.99), and a legend or title
// longer than the usual margin widens its figure instead of running off its edge.
TEST(Figures, TickLabelsAreDistinctAndLongLabelsFit) {
  const std::string svg = convergence_svg({1.99012, 1.99031, 1.99040, 1.99047, 1.99049});
  const Xml xml(svg);
  ASSERT_NE(xml.doc, nullptr);
  std::vector<std::string> y_ticks;
  for (const auto& t : xml.nodes("//*[local-name()='g'][@class='tick-labels']/"
                                 "*[local-name()='text'][@text-anchor='end']"))
    y_ticks.push_back(t.at("#text"));
  ASSERT_GE(y_ticks.size(), 3u);
  for (std::size_t i = 1; i < y_ticks.size(); ++i) EXPECT_NE(y_ticks[i], y_ticks[i - 1]) << svg;
  EXPECT_EQ(y_ticks.front().rfind("1.990", 0), 0u) << y_ticks.front();

  const Xml wide(knowledge_histogram_svg({{1.0, 2.0, std::numeric_limits<double>::infinity()}}));
  ASSERT_NE(wide.doc, nullptr);
  const auto root = wide.nodes("/*[local-name()='svg']");
  ASSERT_EQ(root.size(), 1u);
  // The title (bold 15 px) says what is not shown; the figure is as wide as it needs.
  const auto title = wide.nodes("//*[local-name()='text'][@font-weight='bold']");
  ASSERT_EQ(title.size(), 1u);
  EXPECT_NE(title[0].at("#text").find("without a tracker, not shown"), std::string::npos);
  EXPECT_GE(std::stod(root[0].at("width")),
            70 + 0.6 * 15 * static_cast<double>(title[0].at("#text").size()));
}
