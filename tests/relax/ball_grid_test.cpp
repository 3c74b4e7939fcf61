// BallGrid (src/relax/ball_grid.h): a query must visit every ball whose reach contains the point,
// so that the error pins' and snaps' tests give the same answers as a scan over all the balls.
#include "relax/ball_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace isoremesh::relaxation {
namespace {

struct Ball {
  Vec3 centre;
  double reach;
};

bool inside(const Ball& b, const Vec3& p) { return norm(b.centre - p) < b.reach; }

// Every ball containing p, found by the grid and by a scan.
std::vector<std::uint32_t> found_by_grid(const BallGrid& grid, const std::vector<Ball>& balls,
                                         const Vec3& p) {
  std::vector<std::uint32_t> found;
  grid.any_near(p, [&](std::uint32_t k) {
    if (inside(balls[k], p)) found.push_back(k);
    return false;  // keep visiting: collect them all
  });
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  return found;
}

std::vector<std::uint32_t> found_by_scan(const std::vector<Ball>& balls, const Vec3& p) {
  std::vector<std::uint32_t> found;
  for (std::uint32_t k = 0; k < balls.size(); ++k)
    if (inside(balls[k], p)) found.push_back(k);
  return found;
}

// Random balls around `origin` with reaches from 0 to `max_reach`, queried at random points and
// at points just inside each ball along an axis and a diagonal.
void expect_same_as_scan(double cell, const Vec3& origin, double spread, double max_reach, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> coordinate(-spread, spread), unit(0.0, 1.0);
  std::vector<Ball> balls;
  BallGrid grid(cell);
  for (std::uint32_t k = 0; k < 300; ++k) {
    const Vec3 c = origin + Vec3{coordinate(random), coordinate(random), coordinate(random)};
    const double reach = k % 50 == 0 ? 0.0 : max_reach * unit(random);
    balls.push_back({c, reach});
    grid.insert(c, reach, k);
  }
  std::vector<Vec3> queries;
  for (int i = 0; i < 2000; ++i)
    queries.push_back(origin + Vec3{coordinate(random), coordinate(random), coordinate(random)});
  const double just = 1.0 - 1e-12;
  for (const Ball& b : balls) {
    queries.push_back(b.centre + Vec3{b.reach * just, 0.0, 0.0});
    queries.push_back(b.centre - Vec3{0.0, 0.0, b.reach * just});
    const double d = b.reach * just / std::sqrt(3.0);
    queries.push_back(b.centre + Vec3{d, -d, d});
  }
  int hits = 0;
  for (const Vec3& p : queries) {
    const std::vector<std::uint32_t> expected = found_by_scan(balls, p);
    ASSERT_EQ(found_by_grid(grid, balls, p), expected) << "query " << p.x << " " << p.y << " " << p.z;
    hits += expected.empty() ? 0 : 1;
  }
  EXPECT_GT(hits, 300);  // the queries do fall inside balls
}

TEST(BallGrid, FindsEveryBallContainingAPoint) {
  expect_same_as_scan(0.1, {0.0, 0.0, 0.0}, 1.0, 0.1, 1);   // reaches up to the cell size
  expect_same_as_scan(0.02, {0.0, 0.0, 0.0}, 1.0, 0.3, 2);  // up to 15 cells: some are large
  expect_same_as_scan(1.0, {0.0, 0.0, 0.0}, 1.0, 0.05, 3);  // many balls in a cell
}

TEST(BallGrid, ExactFarFromTheOrigin) {
  // Coordinates around 10^6 with reaches of 10^-3: the bounds round to the coordinates' ulps.
  expect_same_as_scan(1e-3, {1e6, -2e6, 3e6}, 0.01, 1e-3, 4);
}

TEST(BallGrid, FindsBallsReachingJustAcrossACellBoundary) {
  // Each ball reaches a hair's breadth (10^-11 of its reach) across a cell boundary, and the query
  // lies just inside the ball, across that boundary: bounds rounded inwards would miss it.
  const double cell = 0.125;
  std::vector<Ball> balls;
  std::vector<Vec3> queries;
  BallGrid grid(cell);
  for (int k = -4; k < 4; ++k)
    for (int axis = 0; axis < 3; ++axis)
      for (const double side : {-1.0, 1.0}) {
        const double reach = 0.05 + 0.01 * (k + 4);
        Vec3 c{0.3, -0.2, 0.1};
        c[axis] = k * cell - side * reach * (1.0 - 1e-11);
        Vec3 q = c;
        q[axis] = c[axis] + side * reach * (1.0 - 1e-12);
        grid.insert(c, reach, static_cast<std::uint32_t>(balls.size()));
        balls.push_back({c, reach});
        queries.push_back(q);
      }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const std::vector<std::uint32_t> found = found_by_grid(grid, balls, queries[i]);
    EXPECT_NE(std::find(found.begin(), found.end(), static_cast<std::uint32_t>(i)), found.end())
        << "ball " << i;
    EXPECT_EQ(found, found_by_scan(balls, queries[i]));
  }
}

TEST(BallGrid, DegenerateCellScansAllBalls) {
  for (const double cell : {0.0, -1.0, std::numeric_limits<double>::infinity()})
    expect_same_as_scan(cell, {0.0, 0.0, 0.0}, 1.0, 0.2, 5);
}

TEST(BallGrid, VisitsOnlyBallsNearTheQuery) {
  BallGrid grid(1.0);
  for (std::uint32_t k = 0; k < 1000; ++k) grid.insert({10.0 * k, 0.0, 0.0}, 0.5, k);
  int visited = 0;
  EXPECT_FALSE(grid.any_near({5000.2, 0.0, 0.0}, [&](std::uint32_t k) {
    ++visited;
    EXPECT_EQ(k, 500U);
    return false;
  }));
  EXPECT_LE(visited, 1);
  EXPECT_TRUE(grid.any_near({5000.2, 0.0, 0.0}, [&](std::uint32_t k) { return k == 500U; }));
  EXPECT_FALSE(grid.any_near({5005.0, 0.0, 0.0}, [](std::uint32_t) { return true; }));
}

}  // namespace
}  // namespace isoremesh::relaxation
