// The Model under the prior covariance estimator (covariance_prior.h).

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using core::Label;

Options prior_options(DensityUnit unit = DensityUnit::feature) {
  Options o;
  o.covariance = CovarianceEstimator::prior;
  o.density_unit = unit;
  o.seed = 11;
  return o;
}

// Two overlapping 48-d mixtures (the bench's "easy" level), scaled.
testing::Stream mixture_stream(std::size_t n, unsigned seed, float scale = 1.0f) {
  testing::MixtureSpec spec;
  spec.between = 0.03;
  testing::Mixture mixture(spec, seed);
  return mixture.draw(n, scale);
}

Model train(const Options& options, const testing::Stream& s, std::size_t n) {
  Model model(s.features.front().size(), options);
  for (std::size_t i = 0; i < n; ++i) model.add(s.features[i], s.labels[i]);
  return model;
}

double balanced_accuracy(const Model& model, const testing::Stream& test) {
  const Eigen::VectorXd p = model.evaluate(testing::as_matrix(test.features)).probability;
  double tp = 0, fn = 0, tn = 0, fp = 0;
  for (std::size_t i = 0; i < test.labels.size(); ++i) {
    const bool yes = p[static_cast<Eigen::Index>(i)] > 0.5;
    if (test.labels[i] == Label::effect) (yes ? tp : fn) += 1; else (yes ? fp : tn) += 1;
  }
  return 0.5 * (tp / (tp + fn) + tn / (tn + fp));
}

void expect_same_structure(const Model& a, const Model& b) {
  ASSERT_EQ(a.components().size(), b.components().size());
  for (std::size_t k = 0; k < a.components().size(); ++k) {
    EXPECT_EQ(a.components()[k].label, b.components()[k].label);
    EXPECT_EQ(a.components()[k].members, b.components()[k].members);
  }
  EXPECT_EQ(a.statistics().splits, b.statistics().splits);
  EXPECT_EQ(a.statistics().merges, b.statistics().merges);
}

TEST(ModelPrior, MultiplyingTheFeaturesByFourChangesNoDecisionBitForBit) {
  // ×4 is exact in binary: every covariance is exactly 16 times larger, and
  // every squared Mahalanobis distance, test, decision and confidence is
  // the same to the last bit. P moves only by the rounding of log det.
  const testing::Stream s = mixture_stream(300, 21), big = mixture_stream(300, 21, 4.0f);
  Model a(48, prior_options(DensityUnit::data)), b(48, prior_options(DensityUnit::data));
  for (std::size_t i = 0; i < 200; ++i) {
    a.add(s.features[i], s.labels[i]);
    b.add(big.features[i], big.labels[i]);
    ASSERT_EQ(a.components().size(), b.components().size()) << "after sample " << i;
  }
  expect_same_structure(a, b);
  ASSERT_GE(a.statistics().splits, 1u);
  for (std::size_t k = 0; k < a.components().size(); ++k) {
    const Gaussian& ga = a.components()[k].gaussian;
    const Gaussian& gb = b.components()[k].gaussian;
    EXPECT_EQ(Eigen::MatrixXd(16.0 * ga.covariance()), gb.covariance());
    for (std::size_t i = 200; i < 300; ++i) {
      ASSERT_EQ(ga.mahalanobis_squared(s.features[i].cast<double>()),
                gb.mahalanobis_squared(big.features[i].cast<double>()));
    }
  }
  const std::vector<core::Feature> qa(s.features.begin() + 200, s.features.end());
  const std::vector<core::Feature> qb(big.features.begin() + 200, big.features.end());
  const Scores sa = a.evaluate(testing::as_matrix(qa)), sb = b.evaluate(testing::as_matrix(qb));
  for (Eigen::Index i = 0; i < sa.probability.size(); ++i) {
    EXPECT_EQ(sa.confidence[i], sb.confidence[i]);
    EXPECT_NEAR(sa.probability[i], sb.probability[i], 1e-12);
    EXPECT_NEAR(sa.choice_weight[i], sb.choice_weight[i], 1e-10);
  }
}

TEST(ModelPrior, TenTimesAndOneTenthGiveTheSameModelToRounding) {
  const testing::Stream s = mixture_stream(300, 22);
  const std::vector<core::Feature> queries(s.features.begin() + 200, s.features.end());
  const Model reference = train(prior_options(DensityUnit::data), s, 200);
  const Scores expected = reference.evaluate(testing::as_matrix(queries));
  for (float scale : {10.0f, 0.1f}) {
    const testing::Stream scaled = mixture_stream(300, 22, scale);
    const Model model = train(prior_options(DensityUnit::data), scaled, 200);
    expect_same_structure(reference, model);
    for (std::size_t k = 0; k < model.components().size(); ++k) {
      const Eigen::MatrixXd& c = model.components()[k].gaussian.covariance();
      const Eigen::MatrixXd& r = reference.components()[k].gaussian.covariance();
      EXPECT_TRUE(c.isApprox(double(scale) * double(scale) * r, 1e-5)) << "scale " << scale;
    }
    const std::vector<core::Feature> q(scaled.features.begin() + 200, scaled.features.end());
    const Scores got = model.evaluate(testing::as_matrix(q));
    for (Eigen::Index i = 0; i < got.probability.size(); ++i) {
      EXPECT_NEAR(got.probability[i], expected.probability[i], 1e-4) << "scale " << scale;
      EXPECT_NEAR(got.confidence[i], expected.confidence[i], 1e-4) << "scale " << scale;
    }
  }
}

TEST(ModelPrior, InFeatureUnitsPIsNotScaleFree) {
  // The "1 +" of P(e|x) is a unit density: ×10 makes every 48-d density
  // 10⁻⁴⁸ times smaller and P collapses to one half; the data unit undoes it.
  const testing::Stream big = mixture_stream(300, 23, 10.0f);
  const std::vector<core::Feature> q(big.features.begin() + 200, big.features.end());
  const Model feature_units = train(prior_options(DensityUnit::feature), big, 200);
  const Model data_units = train(prior_options(DensityUnit::data), big, 200);
  const Eigen::VectorXd pf = feature_units.evaluate(testing::as_matrix(q)).probability;
  const Eigen::VectorXd pd = data_units.evaluate(testing::as_matrix(q)).probability;
  EXPECT_LT((pf.array() - 0.5).abs().maxCoeff(), 1e-6);
  EXPECT_GT((pd.array() - 0.5).abs().mean(), 0.1);
  // The decisions of the structure are the same in both units.
  expect_same_structure(feature_units, data_units);
}

TEST(ModelPrior, CovariancesArePositiveDefiniteAndWellConditionedFromOneSample) {
  // 48-d, one to five samples: Σ = (S + ν₀Ψ)/(n + ν₀) has rank p whatever n.
  const testing::Stream s = mixture_stream(60, 24);
  for (bool one_class : {true, false}) {
    Model model(48, prior_options());
    for (std::size_t n = 1, i = 0; n <= 5; ++i) {
      if (one_class && s.labels[i] != Label::effect) continue;
      model.add(s.features[i], s.labels[i]);
      for (const Component& c : model.components()) {
        const Eigen::MatrixXd& sigma = c.gaussian.covariance();
        ASSERT_EQ(Eigen::LLT<Eigen::MatrixXd>(sigma).info(), Eigen::Success) << "n " << n;
        const Eigen::VectorXd eig =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sigma).eigenvalues();
        EXPECT_GT(eig.minCoeff(), 0.0) << "n " << n;
        EXPECT_LT(eig.maxCoeff() / eig.minCoeff(), 100.0) << "n " << n;
        EXPECT_TRUE(std::isfinite(c.gaussian.log_determinant()));
      }
      for (std::size_t j = 0; j < 10; ++j) {
        const double p = model.probability(s.features[j]);
        EXPECT_TRUE(std::isfinite(p) && p >= 0.0 && p <= 1.0) << p;
        EXPECT_EQ(model.confidence(s.features[j]), 0.0);  // n ≤ p: no confidence
      }
      ++n;
    }
  }
}

TEST(ModelPrior, EveryComponentFollowsTheCurrentPriorOfItsClass) {
  // After every sample, each component's Gaussian is exactly what its
  // members and the current Ψ_c give, and Ψ_c is a pure function of the
  // samples in order: what loading a state recomputes.
  const testing::Stream s = mixture_stream(160, 25);
  Model model(48, prior_options());
  const double nu0 = 48.0;
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    model.add(s.features[i], s.labels[i]);
    SampleMoments moments(48);
    for (std::size_t j = 0; j <= i; ++j) moments.add(s.features[j], s.labels[j]);
    for (Label label : {Label::effect, Label::no_effect}) {
      if (model.sample_count(label) == 0) continue;
      ASSERT_EQ(model.prior_scale(label).psi, class_prior_scale(moments, label).psi) << i;
    }
    for (const Component& c : model.components()) {
      const CovarianceRule rule = CovarianceRule::prior(model.prior_scale(c.label).psi, nu0);
      const Component fresh = make_component(c.label, c.members, model.features(), rule);
      ASSERT_EQ(fresh.gaussian.covariance(), c.gaussian.covariance()) << "after sample " << i;
    }
  }
  EXPECT_GE(model.statistics().splits, 1u);
}

TEST(ModelPrior, RebuildEqualsTrainingInOrderAndFollowsACorrectedLabel) {
  const testing::Stream s = mixture_stream(120, 26);
  std::vector<core::Sample> samples;
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    samples.push_back({s.features[i], s.labels[i], core::LabelSource::detector, std::int64_t(i)});
  }
  const Model trained = train(prior_options(DensityUnit::data), s, s.features.size());
  EXPECT_EQ(Model::rebuild(48, prior_options(DensityUnit::data), samples).to_json(),
            trained.to_json());

  samples[3].label = core::opposite(samples[3].label);
  const Model corrected = Model::rebuild(48, prior_options(DensityUnit::data), samples);
  EXPECT_EQ(corrected.labels()[3], samples[3].label);
  SampleMoments moments(48);
  for (const core::Sample& x : samples) moments.add(x.feature, x.label);
  for (Label label : {Label::effect, Label::no_effect}) {
    EXPECT_EQ(corrected.prior_scale(label).psi, class_prior_scale(moments, label).psi);
    EXPECT_NE(corrected.prior_scale(label).psi, trained.prior_scale(label).psi);
  }
  EXPECT_EQ(Model::from_json(corrected.to_json()).to_json(), corrected.to_json());
}

TEST(ModelPrior, PredictiveHasTheDegreesOfFreedomOfThePrior) {
  const Model paper(48), prior(48, prior_options());
  EXPECT_FALSE(paper.predictive(48));
  EXPECT_FALSE(prior.predictive(48));
  EXPECT_EQ(paper.predictive(60)->dof, 12.0);
  EXPECT_EQ(prior.predictive(60)->dof, 48.0 + 60 - 48 + 1);
}

TEST(ModelPrior, BeatsThePaperAtABadlyChosenVarianceOnOverlappingMixtures) {
  // 48-d, two overlapping mixtures of anisotropic blobs whose variances are
  // near 0.01: c = 0.01 makes every direction a component has not seen
  // 1/n as wide as the data. Mean over three streams after 100 samples (the
  // bench measures 0.73 against 0.55, medians of 8).
  double prior = 0, paper = 0;
  for (unsigned seed : {31u, 32u, 33u}) {
    testing::MixtureSpec spec;
    spec.between = 0.03;
    testing::Mixture mixture(spec, seed);
    const testing::Stream s = mixture.draw(100), test = mixture.draw(600);
    Options bad;
    bad.initial_variance = 0.01;
    prior += balanced_accuracy(train(prior_options(), s, 100), test) / 3;
    paper += balanced_accuracy(train(bad, s, 100), test) / 3;
  }
  EXPECT_GT(prior, 0.65);
  EXPECT_GT(prior, paper + 0.08) << "prior " << prior << ", paper " << paper;
}

}  // namespace
}  // namespace affmap::engine::cmm
