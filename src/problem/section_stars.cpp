// The problem file's `stars` block (docs/problem-files.md, "Stars"): the catalogue the
// trackers' star tests count (docs/model.md 21), read once and seen through each tracker's
// cone and magnitude limit.
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "problem/sections.hpp"
#include "stplace/core/error.hpp"
#include "stplace/model/environment/stars.hpp"
#include "stplace/problem/json_reader.hpp"

namespace stplace {

void read_stars(const json* value, Problem& p, const std::string& base_directory) {
  std::string given = "bsc5";
  if (value) {
    const ObjectReader r(*value, "stars", {"catalogue", "comment"});
    given = r.string("catalogue", "bsc5");
    if (given.empty())
      throw InputError("stars.catalogue",
                       "expected \"bsc5\" or the path of a CSV file "
                       "ra_deg,dec_deg,vmag, got \"\"");
  }
  bool any = false;
  for (const TrackerEntry& e : p.trackers) any = any || e.tracker.stars.has_value();
  p.flight.star_attitude = any;
  if (!any) return;  // a catalogue no tracker counts is not read
  const bool bsc5 = given == "bsc5";
  p.star_catalogue = bsc5 ? given : resolve_path(given, base_directory);
  const std::vector<CatalogueStar> catalogue =
      bsc5 ? read_bsc5(kBsc5Path, "stars.catalogue")
           : read_star_csv(p.star_catalogue, "stars.catalogue");
  // One field per distinct cone and limit: heads of one model share it (and its memo).
  std::map<std::pair<double, double>, std::shared_ptr<const StarField>> fields;
  for (TrackerEntry& e : p.trackers) {
    if (!e.tracker.stars) continue;
    const double half = 0.5 * e.fov_rad, limit = e.tracker.stars->magnitude_limit;
    auto& field = fields[{half, limit}];
    if (!field) field = std::make_shared<const StarField>(catalogue, limit, half);
    e.tracker.stars->field = field;
  }
}

void write_stars(const Problem& p, json& j) {
  if (!p.star_catalogue.empty()) j["stars"] = {{"catalogue", p.star_catalogue}};
}

}  // namespace stplace
