// The Hungarian solver against brute force over every assignment of small random matrices,
// plus hand cases and large matrices with a planted optimum.
#include "assignment/hungarian.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace orchard::assignment {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Best (largest number of allowed pairs, then least cost) over every partial assignment.
struct BruteForce {
  const Eigen::MatrixXd& cost;
  double max_cost;
  int best_count = -1;
  double best_cost = 0.0;
  std::vector<char> col_used;

  bool Allowed(int i, int j) const { return cost(i, j) != kInf && cost(i, j) <= max_cost; }

  void Search(int row, int count, double sum) {
    if (row == cost.rows()) {
      if (count > best_count || (count == best_count && sum < best_cost)) {
        best_count = count;
        best_cost = sum;
      }
      return;
    }
    // The remaining rows cannot lift the count to the best one: prune.
    if (count + (cost.rows() - row) < best_count) return;
    Search(row + 1, count, sum);  // row unassigned
    for (int j = 0; j < cost.cols(); ++j) {
      if (col_used[j] || !Allowed(row, j)) continue;
      col_used[j] = 1;
      Search(row + 1, count + 1, sum + cost(row, j));
      col_used[j] = 0;
    }
  }

  static BruteForce Run(const Eigen::MatrixXd& cost, double max_cost = kInf) {
    BruteForce b{cost, max_cost};
    b.col_used.assign(cost.cols(), 0);
    b.Search(0, 0, 0.0);
    return b;
  }
};

// The result is a valid assignment of allowed pairs whose reported cost is its cost.
void ExpectConsistent(const Eigen::MatrixXd& cost, const Assignment& a, double max_cost = kInf) {
  ASSERT_EQ(a.row_to_col.size(), static_cast<size_t>(cost.rows()));
  ASSERT_EQ(a.col_to_row.size(), static_cast<size_t>(cost.cols()));
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < cost.rows(); ++i) {
    const int j = a.row_to_col[i];
    if (j < 0) continue;
    ASSERT_LT(j, cost.cols());
    EXPECT_EQ(a.col_to_row[j], i);
    EXPECT_NE(cost(i, j), kInf) << "forbidden pair (" << i << ", " << j << ") assigned";
    EXPECT_LE(cost(i, j), max_cost);
    sum += cost(i, j);
    ++count;
  }
  for (int j = 0; j < cost.cols(); ++j) {
    if (a.col_to_row[j] >= 0) {
      EXPECT_EQ(a.row_to_col[a.col_to_row[j]], j);
    }
  }
  EXPECT_EQ(a.num_assigned, count);
  EXPECT_NEAR(a.total_cost, sum, 1e-9 * (1.0 + std::abs(sum)));
}

Eigen::MatrixXd RandomMatrix(std::mt19937& rng, int rows, int cols, double forbidden_fraction,
                             bool integral) {
  std::uniform_real_distribution<double> real(-5.0, 20.0);
  std::uniform_int_distribution<int> small_int(0, 4);  // many ties
  std::bernoulli_distribution forbidden(forbidden_fraction);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      m(i, j) = forbidden(rng) ? kInf : (integral ? small_int(rng) : real(rng));
    }
  }
  return m;
}

TEST(HungarianTest, MatchesBruteForceOnRandomSmallMatrices) {
  std::mt19937 rng(20240612);
  std::uniform_int_distribution<int> size(0, 7);
  const double fractions[] = {0.0, 0.0, 0.2, 0.5, 0.8, 1.0};
  int checked = 0, with_forbidden_rows_left = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    const int rows = size(rng), cols = size(rng);
    const double fraction = fractions[trial % 6];
    const bool integral = (trial / 6) % 2 == 0;
    const Eigen::MatrixXd cost = RandomMatrix(rng, rows, cols, fraction, integral);
    const absl::StatusOr<Assignment> a = SolveAssignment(cost);
    ASSERT_TRUE(a.ok()) << a.status();
    ExpectConsistent(cost, *a);
    const BruteForce best = BruteForce::Run(cost);
    ASSERT_EQ(a->num_assigned, best.best_count) << "trial " << trial << "\n" << cost;
    ASSERT_NEAR(a->total_cost, best.best_cost, 1e-9) << "trial " << trial << "\n" << cost;
    if (fraction == 0.0) {
      EXPECT_EQ(a->num_assigned, std::min(rows, cols));
    }
    if (a->num_assigned < std::min(rows, cols)) ++with_forbidden_rows_left;
    ++checked;
  }
  EXPECT_EQ(checked, 6000);
  EXPECT_GT(with_forbidden_rows_left, 500);  // the gated cases were really exercised
}

TEST(HungarianTest, GateMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> size(1, 7);
  std::uniform_real_distribution<double> gate(0.0, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::MatrixXd cost = RandomMatrix(rng, size(rng), size(rng), 0.1, false);
    HungarianOptions options;
    options.max_cost = gate(rng);
    const absl::StatusOr<Assignment> a = SolveAssignment(cost, options);
    ASSERT_TRUE(a.ok()) << a.status();
    ExpectConsistent(cost, *a, options.max_cost);
    const BruteForce best = BruteForce::Run(cost, options.max_cost);
    ASSERT_EQ(a->num_assigned, best.best_count) << "trial " << trial;
    ASSERT_NEAR(a->total_cost, best.best_cost, 1e-9) << "trial " << trial;
  }
}

TEST(HungarianTest, HandCaseSquare) {
  Eigen::MatrixXd cost(3, 3);
  cost << 4, 1, 3,  //
      2, 0, 5,      //
      3, 2, 2;
  const absl::StatusOr<Assignment> a = SolveAssignment(cost);
  ASSERT_TRUE(a.ok());
  // 1 + 2 + 2 = 5 is the optimum (row 0 -> 1, row 1 -> 0, row 2 -> 2).
  EXPECT_EQ(a->row_to_col, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(a->col_to_row, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(a->total_cost, 5.0);
  EXPECT_EQ(a->num_assigned, 3);
  EXPECT_EQ(a->num_forbidden, 0);
}

TEST(HungarianTest, HandCaseWideAndTall) {
  Eigen::MatrixXd wide(2, 4);
  wide << 9, 9, 1, 9,  //
      9, 2, 9, 9;
  absl::StatusOr<Assignment> a = SolveAssignment(wide);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{2, 1}));
  EXPECT_EQ(a->col_to_row, (std::vector<int>{-1, 1, 0, -1}));
  EXPECT_DOUBLE_EQ(a->total_cost, 3.0);

  const Eigen::MatrixXd tall = wide.transpose();
  a = SolveAssignment(tall);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{-1, 1, 0, -1}));
  EXPECT_EQ(a->col_to_row, (std::vector<int>{2, 1}));
  EXPECT_DOUBLE_EQ(a->total_cost, 3.0);
}

TEST(HungarianTest, CardinalityBeforeCost) {
  // Row 0 alone could take column 0 at cost 1, but then row 1 (which only accepts column 0)
  // stays out: two pairs at cost 100 + 50 beat one pair at cost 1.
  Eigen::MatrixXd cost(2, 2);
  cost << 1, 100,  //
      50, kInf;
  const absl::StatusOr<Assignment> a = SolveAssignment(cost);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(a->total_cost, 150.0);
  EXPECT_EQ(a->num_forbidden, 1);
}

TEST(HungarianTest, LeastCostAmongMaximumAssignments) {
  // Only column 0 is allowed: the cheaper row must get it, even though row 0 comes first.
  Eigen::MatrixXd cost(2, 2);
  cost << 5, kInf,  //
      1, kInf;
  const absl::StatusOr<Assignment> a = SolveAssignment(cost);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{-1, 0}));
  EXPECT_DOUBLE_EQ(a->total_cost, 1.0);
  EXPECT_EQ(a->num_assigned, 1);
}

TEST(HungarianTest, HugeCostsDoNotBeatForbiddenPairs) {
  // With a big-M emulation of forbidden pairs these costs would be swallowed by rounding.
  Eigen::MatrixXd cost(2, 2);
  cost << 1e300, kInf,  //
      1e300, 1e-300;
  const absl::StatusOr<Assignment> a = SolveAssignment(cost);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{0, 1}));
  EXPECT_EQ(a->num_assigned, 2);
}

TEST(HungarianTest, GateForbidsPairsAboveIt) {
  Eigen::MatrixXd cost(2, 2);
  cost << 0.05, 0.02,  //
      0.30, 0.08;
  HungarianOptions options;
  options.max_cost = 0.10;
  const absl::StatusOr<Assignment> a = SolveAssignment(cost, options);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{0, 1}));
  EXPECT_NEAR(a->total_cost, 0.13, 1e-12);
  options.max_cost = 0.06;
  const absl::StatusOr<Assignment> b = SolveAssignment(cost, options);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->num_assigned, 1);
  EXPECT_EQ(b->num_forbidden, 2);
  // Any single pair is a maximum assignment here; the cheapest one wins.
  EXPECT_EQ(b->row_to_col, (std::vector<int>{1, -1}));
  EXPECT_NEAR(b->total_cost, 0.02, 1e-12);
}

TEST(HungarianTest, AllForbiddenAssignsNothing) {
  const Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(3, 4, kInf);
  const absl::StatusOr<Assignment> a = SolveAssignment(cost);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->num_assigned, 0);
  EXPECT_EQ(a->row_to_col, (std::vector<int>{-1, -1, -1}));
  EXPECT_EQ(a->col_to_row, (std::vector<int>{-1, -1, -1, -1}));
  EXPECT_EQ(a->total_cost, 0.0);
  EXPECT_EQ(a->num_forbidden, 12);
}

TEST(HungarianTest, EmptyMatrices) {
  for (const auto& [rows, cols] : {std::pair{0, 0}, std::pair{0, 3}, std::pair{4, 0}}) {
    const absl::StatusOr<Assignment> a = SolveAssignment(Eigen::MatrixXd(rows, cols));
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a->row_to_col, std::vector<int>(rows, -1));
    EXPECT_EQ(a->col_to_row, std::vector<int>(cols, -1));
    EXPECT_EQ(a->num_assigned, 0);
  }
}

TEST(HungarianTest, RowMajorSpanAgreesWithMatrix) {
  const std::vector<double> flat = {3, 1, kInf,  //
                                    2, 4, 1};
  const absl::StatusOr<Assignment> a = SolveAssignment(2, 3, flat);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->row_to_col, (std::vector<int>{1, 2}));
  EXPECT_DOUBLE_EQ(a->total_cost, 2.0);
}

TEST(HungarianTest, InvalidInputIsRejected) {
  Eigen::MatrixXd nan_cost = Eigen::MatrixXd::Zero(2, 3);
  nan_cost(1, 2) = std::numeric_limits<double>::quiet_NaN();
  absl::StatusOr<Assignment> a = SolveAssignment(nan_cost);
  EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("cost(1, 2) is NaN"), absl::string_view::npos);

  Eigen::MatrixXd minus_inf = Eigen::MatrixXd::Zero(2, 2);
  minus_inf(0, 1) = -kInf;
  EXPECT_EQ(SolveAssignment(minus_inf).status().code(), absl::StatusCode::kInvalidArgument);

  EXPECT_EQ(SolveAssignment(-1, 2, {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SolveAssignment(2, -1, {}).status().code(), absl::StatusCode::kInvalidArgument);
  const std::vector<double> five(5, 1.0);
  EXPECT_EQ(SolveAssignment(2, 3, five).status().code(), absl::StatusCode::kInvalidArgument);

  HungarianOptions bad;
  bad.max_cost = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(bad.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd::Zero(1, 1), bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// cost(i, j) = u_i + v_j + s_ij with s >= 0 and s(i, p(i)) = 0 for a hidden injection p. Every
// row is assigned when rows <= cols, so sum(u) is fixed; with v <= 0 on p's columns and v = 0
// elsewhere, no set of columns has a smaller sum of v, and any other assignment pays s > 0:
// p is the unique optimum. Tall matrices use u = v = 0.
TEST(HungarianTest, LargeMatricesFindThePlantedOptimum) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const auto& [rows, cols] : {std::pair{150, 150}, std::pair{90, 200}, std::pair{200, 60}}) {
    const int n = std::min(rows, cols);
    std::vector<int> rows_perm(rows), cols_perm(cols);
    std::iota(rows_perm.begin(), rows_perm.end(), 0);
    std::iota(cols_perm.begin(), cols_perm.end(), 0);
    std::shuffle(rows_perm.begin(), rows_perm.end(), rng);
    std::shuffle(cols_perm.begin(), cols_perm.end(), rng);
    std::vector<double> u(rows), v(cols, 0.0);
    for (double& x : u) x = rows > cols ? 0.0 : 10.0 * uniform(rng) - 5.0;
    std::vector<int> planted(rows, -1);
    for (int k = 0; k < n; ++k) {
      planted[rows_perm[k]] = cols_perm[k];
      if (rows <= cols) v[cols_perm[k]] = -5.0 * uniform(rng);
    }
    Eigen::MatrixXd cost(rows, cols);
    double optimum = 0.0;
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        const double slack = planted[i] == j ? 0.0 : 0.01 + uniform(rng);
        cost(i, j) = u[i] + v[j] + slack;
      }
      if (planted[i] >= 0) optimum += cost(i, planted[i]);
    }
    const absl::StatusOr<Assignment> a = SolveAssignment(cost);
    ASSERT_TRUE(a.ok());
    ExpectConsistent(cost, *a);
    EXPECT_EQ(a->num_assigned, n);
    EXPECT_NEAR(a->total_cost, optimum, 1e-7) << rows << " x " << cols;
    EXPECT_EQ(a->row_to_col, planted) << rows << " x " << cols;
  }
}

}  // namespace
}  // namespace orchard::assignment
