// The clearance tracker's bounds (src/clearance.hpp ClearanceTracker::observe) against its loop
// over every box at every sample (observeEveryBox), bit for bit: the minima and their first times,
// the first warning, the contact, what observe() returns; on random walks among hundreds of boxes
// (grazing, entering, hovering with noise beside them, leaving them), with positions that are not
// finite, far from the origin, and the minima read halfway. And the bounds look at far fewer
// (box, sample) pairs than the loop on a flight past many boxes.
#include <catch2/catch.hpp>

#ifdef FORMATION_HAVE_SIM_CORE
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <formation/random.hpp>

#include "clearance.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool sameEvent(const ClearanceEvent& a, const ClearanceEvent& b) {
  return a.box == b.box && sameBits(a.t, b.t) && sameBits(a.clearance, b.clearance) && sameBits(a.speed, b.speed);
}

// The boxes, minima and events of the two trackers that differ (0: the same bits).
int differing(const ClearanceTracker& a, const ClearanceTracker& b) {
  int bad = 0;
  for (std::size_t k = 0; k < a.minima().size(); ++k)
    bad += !(sameBits(a.minima()[k].min_clearance, b.minima()[k].min_clearance) && sameBits(a.minima()[k].t_min, b.minima()[k].t_min));
  bad += !sameEvent(a.warning(), b.warning());
  bad += !sameEvent(a.contact(), b.contact());
  return bad;
}

// m boxes on a grid 3 m apart over 3 layers, of random sizes.
std::vector<AxisBox<double>> boxGrid(int m, std::uint64_t seed, V3 origin = V3::Zero()) {
  Random rng(seed);
  std::vector<AxisBox<double>> b;
  for (int k = 0; k < m; ++k) {
    const V3 lo = origin + V3(3.0 * (k % 10), 3.0 * ((k / 10) % 10), 3.0 * (k / 100));
    b.push_back({lo, lo + V3(rng.uniform(0.2, 2.0), rng.uniform(0.2, 2.0), rng.uniform(0.2, 2.0))});
  }
  return b;
}

struct Walk {
  long samples = 0, returned_differently = 0;
};

// A walk of `steps` samples: drifts, hovers with noise and turns back, through the boxes' region;
// every sample to both trackers. `odd`: a few samples not finite. `read`: the minima read every
// 1000 samples (a partial block flushed).
Walk walk(ClearanceTracker& bounded, ClearanceTracker& every, int steps, std::uint64_t seed, V3 start, bool odd, bool read) {
  Random rng(seed);
  Walk w;
  V3 p = start, v(0.5, 0.3, 0.05);
  for (int j = 0; j < steps; ++j) {
    const int phase = (j / 700) % 4;  // drift, hover, drift back, hover
    if (phase == 0) p += v * 0.002;
    if (phase == 2) p -= v * 0.002 * 0.9;
    p += V3(rng.normal(), rng.normal(), rng.normal()) * (phase % 2 ? 0.003 : 0.001);
    if (j % 900 == 0) v = V3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 0.3)) * 3;
    V3 q = p;
    if (odd && j % 1111 == 500) q.x() = std::numeric_limits<double>::quiet_NaN();
    if (odd && j % 1111 == 900) q.y() = std::numeric_limits<double>::infinity();
    const double t = 0.002 * j;
    const V3 vel = v + V3(0, 0, 0.01 * (j % 7));
    w.returned_differently += bounded.observe(q, vel, t) != every.observeEveryBox(q, vel, t);
    ++w.samples;
    if (read && j % 1000 == 999) (void)bounded.minima();
  }
  return w;
}

}  // namespace

TEST_CASE("clearance bounds: the same minima, times and warning as every box at every sample, on random walks",
          "[clearance]") {
  int walks = 0, warned = 0;
  for (int m : {1, 7, 60, 300})
    for (double warn : {0.0, 0.3, 2.0})
      for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        const std::vector<AxisBox<double>> boxes = boxGrid(m, seed * 7 + static_cast<std::uint64_t>(m));
        ClearanceTracker bounded(boxes, 0.27, warn, false), every(boxes, 0.27, warn, false);
        const Walk w = walk(bounded, every, 6000, seed * 13 + static_cast<std::uint64_t>(m), V3(-1, 1, 0.5), seed == 2, seed == 1);
        INFO("boxes " << m << " warn " << warn << " seed " << seed);
        CHECK(w.returned_differently == 0);
        CHECK(differing(bounded, every) == 0);
        warned += every.warning().happened();
        ++walks;
      }
  CHECK(walks == 24);
  CHECK(warned >= 8);  // the warnings were compared, not only their absence
}

TEST_CASE("clearance bounds: a solid scene's contact at the same sample, and nothing after", "[clearance]") {
  int contacts = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const std::vector<AxisBox<double>> boxes = boxGrid(120, seed);
    ClearanceTracker bounded(boxes, 0.27, seed % 2 ? 0.5 : 0.0, true), every(boxes, 0.27, seed % 2 ? 0.5 : 0.0, true);
    const Walk w = walk(bounded, every, 8000, seed, V3(-0.5, 0.4 + 0.3 * double(seed), 0.8), false, false);
    INFO("seed " << seed);
    CHECK(w.returned_differently == 0);
    CHECK(differing(bounded, every) == 0);
    contacts += every.contact().happened();
  }
  CHECK(contacts >= 3);
}

TEST_CASE("clearance bounds: far from the origin, the same bits, and far fewer clearances than the loop", "[clearance]") {
  // 1e7 m out on every axis (the rounding grows with the coordinates; the margins with it).
  const std::vector<AxisBox<double>> far = boxGrid(100, 3, V3(1e7, -1e7, 1e7));
  ClearanceTracker bounded(far, 0.27, 0.4, true), every(far, 0.27, 0.4, true);
  const Walk w = walk(bounded, every, 5000, 9, V3(1e7 - 1, -1e7 + 1, 1e7 + 0.5), false, true);
  CHECK(w.returned_differently == 0);
  CHECK(differing(bounded, every) == 0);
  // A flight among 300 boxes, drifting, hovering and drifting back, with a warning threshold: the
  // loop computes 300 clearances a sample; the bounds those of the boxes it comes nearer to than
  // before (about half of them while it drifts ahead), a few per block of the others.
  const std::vector<AxisBox<double>> boxes = boxGrid(300, 4);
  ClearanceTracker fast(boxes, 0.27, 0.3, false), loop(boxes, 0.27, 0.3, false);
  const Walk f = walk(fast, loop, 20000, 11, V3(-1, 1, 0.5), false, false);
  CHECK(differing(fast, loop) == 0);
  CHECK(loop.looks() == 300L * f.samples);
  CHECK(fast.looks() * 5 < loop.looks());
  // Hovering among them, swaying 5 cm (periods of 3 to 9 s) with 0.2 mm of noise: once each box's
  // minimum is near its least, a block rarely comes nearer: in the last 20 s, under 2 % of the
  // loop's clearances.
  ClearanceTracker hover(boxes, 0.27, 0.3, false), hover_loop(boxes, 0.27, 0.3, false);
  Random rng(5);
  const V3 at(13.7, 14.6, 2.4);
  long half = 0;
  int returned_differently = 0;
  for (int j = 0; j < 20000; ++j) {
    const double t = 0.002 * j;
    const V3 p = at + 0.05 * V3(std::sin(1.3 * t), std::sin(2.1 * t + 1), std::sin(0.7 * t + 2)) +
                 V3(rng.normal(), rng.normal(), rng.normal()) * 0.0002;
    returned_differently += hover.observe(p, V3::Zero(), t) != hover_loop.observeEveryBox(p, V3::Zero(), t);
    if (j == 9999) half = hover.looks();
  }
  CHECK(returned_differently == 0);
  CHECK(differing(hover, hover_loop) == 0);
  CHECK(hover.looks() * 10 < hover_loop.looks());
  CHECK((hover.looks() - half) * 50 < 300L * 10000);
}
#endif
