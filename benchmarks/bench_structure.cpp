// The structure's clearance (docs/model.md section 16): a 1 deg az/el grid of
// boresights (65 160 directions, the resolution of a mask) against a 100 800
// triangle mesh from one aperture. Target (issue 16): under 2 s on one core.
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "stplace/model/constants.hpp"
#include "stplace/model/sensors/tracker.hpp"
#include "stplace/model/structure/structure.hpp"

namespace {

using namespace stplace;

// A UV sphere of 2 n (n - 1) triangles; beside it a plate, as a bus has both.
std::vector<std::array<Vec3, 3>> mesh(int n) {
  std::vector<std::array<Vec3, 3>> t;
  const Vec3 c{0, 0, 1.5};
  auto at = [&](int i, int j) {
    if (i == 0 || i == n) return c + Vec3{0, 0, i == 0 ? 1.0 : -1.0};
    const double th = kPi * i / n, ph = 2 * kPi * (j % n) / n;
    return c + Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i > 0) t.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
      if (i + 1 < n) t.push_back({at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)});
    }
  t.push_back({Vec3{2, -1, -0.5}, Vec3{2, 1, -0.5}, Vec3{2, 1, 0.5}});
  t.push_back({Vec3{2, -1, -0.5}, Vec3{2, 1, 0.5}, Vec3{2, -1, 0.5}});
  return t;
}

void BM_ClearanceGrid(benchmark::State& state) {
  const Structure s(mesh(static_cast<int>(state.range(0))));
  const Structure::View view = s.seen_from({0, 0, 0});
  std::vector<Vec3> directions;
  for (int el = -90; el <= 90; ++el)
    for (int az = -180; az < 180; ++az)
      directions.push_back(boresight_from_az_el(az * kDeg, el * kDeg));
  for (auto _ : state) {
    double sum = 0;
    for (const Vec3& e : directions) sum += view.angular_distance(e);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["triangles"] = static_cast<double>(s.triangle_count());
  state.counters["directions_per_s"] = benchmark::Counter(
      static_cast<double>(directions.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ClearanceGrid)->Arg(32)->Arg(225)->Unit(benchmark::kMillisecond);

void BM_ViewFromAnAperture(benchmark::State& state) {
  const Structure s(mesh(225));
  for (auto _ : state) benchmark::DoNotOptimize(s.seen_from({0, 0, 0}).ignored_triangles());
}
BENCHMARK(BM_ViewFromAnAperture)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
