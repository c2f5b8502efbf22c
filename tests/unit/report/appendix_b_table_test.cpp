// The Appendix B table's reported figures (issue 11.2): U to two significant digits, rounded
// up, and the result and the components to U's last digit (JJF 1059.1 §5.3.8).

#include "gyrocal/report/appendix_b_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/metrology/appendix_a.hpp"

namespace gyrocal::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// One normal component taken as exact (ν = ∞): the Monte Carlo's 95 % half-width is
// 1.96·u, and the GUM's k = 2 interval is 2·u.
metrology::UncertaintyBudget one_component(double u_arcsec) {
    metrology::UncertaintyBudget b;
    b.measurand = "angular position deviation E";
    b.unit = "arcsec";
    b.components.push_back({"u(p)", "positioning", metrology::EvaluationType::B,
                            metrology::Distribution::normal, u_arcsec, 1.0,
                            metrology::kInfiniteDof});
    return b;
}

TEST(AppendixBTable, UAndTheResultFollowUsLastDigitNotUc) {
    // u_c = 0.0600″, k = 2: U = 0.1200″, two significant digits: "0.12″". Its last digit is
    // 0.01″, so E = 0.1234″ is shown as ±0.12″ and the component as 0.06″; u_c keeps its own
    // two digits, 0.060″. (Taking the quantum from u_c gave "U = 0.120″" and E to 0.001″.)
    // The Monte Carlo's 1.96 × 0.06 = 0.1176″ differs from 0.12″ by 0.0024″, beyond
    // δ = 0.0005″ (u_c = 0.060″ → 60·10⁻³): U is then the Monte Carlo's, rounded up: 0.12″.
    analysis::AnalysisResult r;
    r.uncertainty =
        analysis::report_uncertainty(one_component(0.0600), metrology::Coverage::fixed(2.0));
    EXPECT_DOUBLE_EQ(r.uncertainty->u_reported, 0.12);
    EXPECT_DOUBLE_EQ(r.uncertainty->quantum, 0.01);
    EXPECT_DOUBLE_EQ(r.uncertainty->components_reported.at(0), 0.06);
    analysis::DeviationOutcome e;
    e.result.e = Angle::arcseconds(0.1234);
    r.e = e;
    r.results = analysis::build_result_set(r);
    std::ostringstream out;
    write_appendix_b_table(out, r);
    const std::string t = out.str();
    // The GUM interval failed its validation, so U is the Monte Carlo's, with its probability
    // and no k, in E's statement and in the footer alike (issue 23.2).
    EXPECT_THAT(t, HasSubstr("±0.12″ (U = 0.12″, p = 95 %, Monte Carlo)"));
    EXPECT_THAT(t, HasSubstr("deviation: U = 0.12″, p = 95 %, Monte Carlo"));
    EXPECT_THAT(t, HasSubstr("did not validate"));
    EXPECT_THAT(t, Not(HasSubstr("0.120″")));
    EXPECT_THAT(t, HasSubstr("±0.12″"));
    EXPECT_THAT(t, HasSubstr("u_c = 0.060″"));
}

TEST(AppendixBTable, AppendixAsOwnInputsWithTheMonteCarloBeside) {
    // Appendix A: u_c = 0.1451″ → 0.15″, GUM U = 0.2903″. The Monte Carlo takes u(r) as
    // 0.09″·t₉, whose standard deviation is 0.09·√(9/7) = 0.10205″: by hand (the convolution
    // of the three uniforms with it) the symmetric 95 % half-width is about 0.297″. The
    // endpoints differ from ±0.2903″ by about 0.007″ > δ = 0.005″: the GUM is not validated,
    // and U is the Monte Carlo's 0.297″, rounded up to 0.30″, as the GUM's would be.
    metrology::AppendixAInputs in;
    in.repeatability_arcsec = 0.09;
    const auto u = analysis::report_uncertainty(metrology::appendix_a_budget(in),
                                                metrology::Coverage::fixed(2.0));
    EXPECT_DOUBLE_EQ(u.uc_reported, 0.15);
    EXPECT_NEAR(u.expanded.u_expanded, 0.2903, 1e-4);
    ASSERT_TRUE(u.monte_carlo && u.validation);
    EXPECT_NEAR(u.monte_carlo->symmetric.half_width(), 0.297, 2 * u.monte_carlo->tolerance);
    EXPECT_NEAR(u.monte_carlo->shortest.half_width(), 0.297, 2 * u.monte_carlo->tolerance);
    EXPECT_DOUBLE_EQ(u.validation->tolerance, 0.005);
    EXPECT_FALSE(u.validation->validated);
    EXPECT_TRUE(u.u_from_monte_carlo);
    EXPECT_DOUBLE_EQ(u.u_reported, 0.30);
    EXPECT_DOUBLE_EQ(u.quantum, 0.01);
    analysis::AnalysisResult r;
    r.uncertainty = u;
    r.results = analysis::build_result_set(r);
    std::ostringstream out;
    write_appendix_b_table(out, r);
    EXPECT_THAT(out.str(), HasSubstr("Monte Carlo (JCGM 101)"));
    EXPECT_THAT(out.str(), HasSubstr("not validated"));
}

}  // namespace
}  // namespace gyrocal::report
