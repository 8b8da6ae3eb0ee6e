// The analysis layer on histories with closed forms: Norton creep with Kachanov damage (and a Kelvin
// primary stage), straight lines with noise, a volumetric strain with a known maximum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/creep.h"
#include "analysis/line_fit.h"
#include "analysis/stages.h"

namespace ra = rockcreep::analysis;

namespace {

// Uniaxial creep under constant stress: Kelvin primary a (1 - exp(-t/tau)) plus Norton secondary creep
// rate e0 accelerated by Kachanov damage, eps_dot = e0 (1 - D)^-n with (1 - D)^(k+1) = 1 - t/t_f:
// eps_dot = e0 (1 - t/t_f)^-p, p = n / (k + 1).
struct Kachanov {
  double a = 2e-4, tau = 2e3;  // primary
  double e0 = 1e-8;            // 1/s, secondary rate without damage
  double n = 3, k = 5;         // Norton and damage exponents
  double t_f = 1e5;            // s
  double p() const { return n / (k + 1); }
  double strain(double t) const {
    const double q = 1 - p();
    return a * (1 - std::exp(-t / tau)) + e0 * t_f / q * (1 - std::pow(1 - t / t_f, q));
  }
  double rate(double t) const { return a / tau * std::exp(-t / tau) + e0 * std::pow(1 - t / t_f, -p()); }
  double damage(double t) const { return 1 - std::pow(1 - t / t_f, 1 / (k + 1)); }
};

// Sample times as an engine makes them: short steps at the start and near failure, long ones between,
// jittered, ending a hair before t_f.
std::vector<double> engine_times(double t_f, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> t;
  for (int i = 0; i <= n; ++i) {
    const double u = (i + (i > 0 && i < n ? jitter(rng) : 0.0)) / n;
    t.push_back(t_f * 0.9995 * (1 - std::cos(M_PI * u)) / 2);  // dense at both ends
  }
  return t;
}

}  // namespace

TEST(LineFit, RecoversALineAndItsSlopeError) {
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) x.push_back(1e9 + 10.0 * i), y.push_back(3.5 - 2e-3 * x.back());
  const ra::LineFit f = ra::fit_line(x, y);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.slope, -2e-3, 1e-12);  // centred design: accurate far from x = 0
  EXPECT_NEAR(f.intercept, 3.5, 1e-3);
  EXPECT_NEAR(f.r_squared, 1, 1e-12);
  // Noise of sd s: the slope's standard error is s / sqrt(sum (x - mean)^2).
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.1);
  double sxx = 0;
  for (int i = 0; i < 50; ++i) y[i] += noise(rng), sxx += std::pow(10.0 * (i - 24.5), 2);
  const ra::LineFit g = ra::fit_line(x, y);
  EXPECT_NEAR(g.slope_error, 0.1 / std::sqrt(sxx), 0.25 * 0.1 / std::sqrt(sxx));
  EXPECT_LT(std::abs(g.slope + 2e-3), 4 * g.slope_error);
  // Too few points or no spread in x: not ok, slope 0.
  EXPECT_FALSE(ra::fit_line(x, y, 3, 4).ok);
  EXPECT_FALSE(ra::fit_line(std::vector<double>(5, 1.0), std::vector<double>(5, 2.0)).ok);
  EXPECT_THROW(ra::fit_line(x, std::vector<double>(3)), std::invalid_argument);
}

TEST(CreepRates, MinimumAndSecondaryRatesOfKelvinPlusNortonKachanov) {
  const Kachanov c;
  // The true minimum of the rate over [0.1 t_f, 0.9 t_f], on a fine grid.
  double true_min = 1e300, t_min = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double t = c.t_f * (0.1 + 0.8 * i / 200000.0);
    if (c.rate(t) < true_min) true_min = c.rate(t), t_min = t;
  }
  ASSERT_GT(t_min, 0.1 * c.t_f);  // an interior minimum: primary decay meets the tertiary acceleration
  ASSERT_LT(t_min, 0.5 * c.t_f);
  const std::vector<double> t = engine_times(c.t_f, 400, 3);
  std::vector<double> axial, lateral;
  for (double ti : t) axial.push_back(c.strain(ti)), lateral.push_back(-2.5 * c.strain(ti));
  const ra::CreepRates r = ra::creep_rates(t, axial, lateral, c.t_f, 0.05);
  EXPECT_EQ(r.samples, 401);
  EXPECT_NEAR(r.min_axial / true_min, 1, 0.02);
  EXPECT_NEAR(r.min_lateral / (2.5 * true_min), 1, 0.02);  // dilation rate, positive
  EXPECT_NEAR(r.time_of_min_axial / t_min, 1, 0.15);       // the minimum is flat
  const double chord = (c.strain(2 * c.t_f / 3) - c.strain(c.t_f / 3)) / (c.t_f / 3);
  EXPECT_NEAR(r.secondary_axial / chord, 1, 0.02);
  EXPECT_NEAR(r.secondary_lateral / (2.5 * chord), 1, 0.02);
  // Without damage (k -> infinity: p -> 0) the secondary rate is the Norton rate once primary has decayed.
  Kachanov steady = c;
  steady.k = 1e12;
  std::vector<double> a2;
  for (double ti : t) a2.push_back(steady.strain(ti));
  const ra::CreepRates s = ra::creep_rates(t, a2, std::vector<double>(t.size(), 0.0), 0.05);
  EXPECT_NEAR(s.secondary_axial / steady.e0, 1, 1e-3);
  EXPECT_NEAR(s.min_axial / steady.e0, 1, 0.01);
}

TEST(CreepRates, NoisyLinearCreepAndSparseSamples) {
  // DEM-like: steady creep with measurement noise of 1e-7 in strain, uneven times.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 1e-7);
  std::uniform_real_distribution<double> step(0.5, 1.5);
  std::vector<double> t{0}, a{0}, l{0};
  while (t.back() < 1e5) {
    t.push_back(t.back() + 100 * step(rng));
    a.push_back(5e-9 * t.back() + noise(rng));
    l.push_back(-1.5e-8 * t.back() + noise(rng));
  }
  const ra::CreepRates r = ra::creep_rates(t, a, l);
  EXPECT_NEAR(r.secondary_axial / 5e-9, 1, 0.01);
  EXPECT_NEAR(r.secondary_lateral / 1.5e-8, 1, 0.01);
  EXPECT_NEAR(r.min_axial / 5e-9, 1, 0.1);  // the smallest of many noisy local fits: biased low, a little
  EXPECT_LT(r.min_axial, r.secondary_axial);
  // Several samples at one time (an equilibration): only the last counts.
  std::vector<double> t2{0, 10, 10, 10, 20, 30}, a2{0, 1, 5, 2, 4, 6}, l2(6, 0.0);
  EXPECT_EQ(ra::creep_rates(t2, a2, l2).samples, 4);
  EXPECT_NEAR(ra::creep_rates(t2, a2, l2).secondary_axial, 0.2, 1e-12);
  // Four samples of a straight line: minimum and secondary rates are its slope.
  const std::vector<double> ts{0, 1e4, 5e4, 1e5}, as{1e-3, 1.1e-3, 1.5e-3, 2e-3};
  const ra::CreepRates sp = ra::creep_rates(ts, as, std::vector<double>(4, 0.0));
  EXPECT_NEAR(sp.secondary_axial, 1e-8, 1e-20);
  EXPECT_NEAR(sp.min_axial, 1e-8, 1e-20);
  // Bad tables are errors, not numbers.
  EXPECT_THROW(ra::creep_rates({0, 2, 1}, {0, 0, 0}, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(ra::creep_rates({0, 1}, {0}, {0, 0}), std::invalid_argument);
  EXPECT_EQ(ra::creep_rates({0}, {0}, {0}).samples, 1);
}

// local_rates keeps running sums over windows that move forward: each rate is the least-squares slope
// of its window (the points within window_fraction T of the sample, and at least its neighbours), as
// fit_line gives it, on a long noisy record with narrow windows far from the first sample (where
// sums without re-centring would cancel) and uneven sampling.
TEST(CreepRates, LocalRatesAreTheLineFitsOfTheirWindows) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 1e-8);
  std::uniform_real_distribution<double> step(0.2, 5);
  std::vector<double> t{0}, y{1e-3};
  while (t.size() < 20000) {
    t.push_back(t.back() + step(rng) * (t.size() % 500 < 50 ? 0.01 : 1.0));  // bursts of dense samples
    y.push_back(1e-3 + 2e-9 * t.back() + 1e-6 * std::sin(t.back() / 3e3) + noise(rng));
  }
  const double T = t.back(), w = 2e-4;
  const std::vector<double> r = ra::local_rates(t, y, T, w);
  ASSERT_EQ(r.size(), t.size());
  double worst = 0;
  for (std::size_t i = 0; i < t.size(); i += 7) {
    auto lo = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t[i] - w * T) - t.begin());
    auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t[i] + w * T) - t.begin());
    lo = std::min(lo, i > 0 ? i - 1 : 0);
    hi = std::max(hi, std::min(t.size(), i + 2));
    const ra::LineFit f = ra::fit_line(t, y, lo, hi);
    ASSERT_TRUE(f.ok);
    const double scale = std::max(std::abs(f.slope), f.slope_error);
    worst = std::max(worst, std::abs(r[i] - f.slope) / scale);
  }
  std::printf("worst difference from the direct fits: %.3g of the slope (or its error)\n", worst);
  EXPECT_LT(worst, 1e-8);
}

TEST(Growth, DamageAtFractionsOfTf) {
  const Kachanov c;
  const std::vector<double> t = engine_times(c.t_f, 2000, 5);
  std::vector<double> d;
  for (double ti : t) d.push_back(0.05 + c.damage(ti));  // 0.05 before the stage
  const auto g = ra::growth_at_fractions(t, d, c.t_f, 20);
  ASSERT_EQ(g.size(), 21u);
  EXPECT_DOUBLE_EQ(g[0].value, 0);
  EXPECT_NEAR(g[10].fraction, 0.5, 1e-15);
  EXPECT_NEAR(g[10].value, c.damage(0.5 * c.t_f), 2e-4);  // last sample at or before t_f / 2
  EXPECT_LE(g[10].value, c.damage(0.5 * c.t_f));
  EXPECT_NEAR(g[20].value, d.back() - d.front(), 0);  // f = 1: the last sample
  // Step semantics: the last sample at or before f t_f.
  const auto h = ra::growth_at_fractions({0, 1, 2, 3}, {10, 11, 15, 30}, 4, 4);
  ASSERT_EQ(h.size(), 5u);
  EXPECT_EQ(h[1].value, 1);   // t = 1
  EXPECT_EQ(h[2].value, 5);   // t = 2
  EXPECT_EQ(h[3].value, 20);  // t = 3
  EXPECT_EQ(h[4].value, 20);
  EXPECT_TRUE(ra::growth_at_fractions({0, 1}, {0, 1}, 0).empty());
}

TEST(TurningPoint, CompactionThenDilatancy) {
  // eps_v = eps_a + 2 eps_l with eps_a = alpha t, eps_l = -beta t^2: largest at t = alpha / (4 beta).
  const double alpha = 1e-6, beta = 1e-9;  // turning at 250 s
  std::vector<double> t, v;
  for (int i = 0; i <= 1000; ++i) t.push_back(i), v.push_back(alpha * i - 2 * beta * i * i);
  const ra::TurningPoint p = ra::volumetric_turning_point(t, v);
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.time, alpha / (4 * beta), 1.0);
  EXPECT_NEAR(p.volumetric_strain, alpha * alpha / (8 * beta), 1e-15);
  EXPECT_NEAR(p.dilation_after, p.volumetric_strain - v.back(), 1e-18);
  // Compaction to the end: no turning point.
  std::vector<double> up;
  for (double ti : t) up.push_back(alpha * ti);
  EXPECT_FALSE(ra::volumetric_turning_point(t, up).found);
}

TEST(Stages, PerStageSummaryOfARampAndAFailedHold) {
  const Kachanov c;
  ra::History h;
  auto add = [&h](double time, int stage, double sa, double ea, double el, double d) {
    h.time.push_back(time), h.stage.push_back(stage), h.axial_stress.push_back(sa);
    h.confining_stress.push_back(0), h.axial_strain.push_back(ea), h.lateral_strain.push_back(el);
    h.volumetric_strain.push_back(ea + 2 * el), h.damage.push_back(d);
  };
  const double e_ramp = 3e-3, sigma = 40e6;
  for (int i = 0; i <= 10; ++i)
    add(4.0 * i, 0, sigma * i / 10, e_ramp * i / 10, -0.3 * e_ramp * i / 10, 0.01);
  const double t0 = 40;
  for (double t : engine_times(c.t_f, 400, 9))
    add(t0 + t, 1, sigma, e_ramp + c.strain(t), -0.3 * e_ramp - 2.5 * c.strain(t), 0.01 + c.damage(t));
  const std::vector<ra::StageInfo> info = {{"load", "ramp", false}, {"creep", "hold", true}};
  const auto s = ra::summarize_stages(h, info, 1, -1);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "load");
  EXPECT_FALSE(s[0].hold);
  EXPECT_DOUBLE_EQ(s[0].axial_stress_end, sigma);
  EXPECT_DOUBLE_EQ(s[0].end_time - s[0].start_time, 40);
  EXPECT_TRUE(s[0].damage_growth.empty());
  EXPECT_TRUE(s[1].hold);
  EXPECT_TRUE(s[1].failed);
  EXPECT_NEAR(s[1].time_to_failure, 0.9995 * c.t_f, 1e-6);  // the stage's last sample
  EXPECT_NEAR(ra::time_to_failure(h, 1), s[1].time_to_failure, 0);
  EXPECT_EQ(s[1].samples, 401);
  // lateral dilates 2.5x faster than the axial strain grows: the volumetric strain turns at once
  EXPECT_TRUE(s[1].turning.found);
  EXPECT_NEAR(s[1].turning.time, 0, 1e-9);
  ASSERT_EQ(s[1].damage_growth.size(), 21u);
  EXPECT_NEAR(s[1].damage_growth.back().value, c.damage(0.9995 * c.t_f), 1e-12);
  // The stage's rates are creep_rates of its samples, with T = t_f.
  const double chord = (c.strain(2 * c.t_f / 3) - c.strain(c.t_f / 3)) / (c.t_f / 3);
  EXPECT_NEAR(s[1].rates.secondary_axial / chord, 1, 0.02);
  // An engine's own t_f is used as T.
  const auto s2 = ra::summarize_stages(h, info, 1, c.t_f);
  EXPECT_DOUBLE_EQ(s2[1].time_to_failure, c.t_f);
  // Not failed: no t_f, no damage growth table.
  const auto s3 = ra::summarize_stages(h, info, -1, -1);
  EXPECT_FALSE(s3[1].failed);
  EXPECT_LT(s3[1].time_to_failure, 0);
  EXPECT_TRUE(s3[1].damage_growth.empty());
  // A stage without samples is left out; a short column is an error naming it.
  EXPECT_EQ(ra::summarize_stages(h, {{"a", "ramp", false}, {"b", "hold", true}, {"c", "hold", true}}, -1, -1)
                .size(),
            2u);
  h.lateral_strain.pop_back();
  EXPECT_THROW(
      {
        try {
          ra::summarize_stages(h, info, -1, -1);
        } catch (const std::invalid_argument &e) {
          EXPECT_NE(std::string(e.what()).find("lateral_strain"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
}
