#include "assignment/hungarian.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace orchard::assignment {
namespace {

// A cost in the ordered group Z x R with lexicographic order: `forbidden` counts the forbidden
// pairs a path or an assignment uses, `cost` sums the allowed costs. The algorithm only adds,
// subtracts and compares costs, so it stays exact for forbidden pairs.
struct LexCost {
  double forbidden = 0.0;  // integral values only
  double cost = 0.0;
};

LexCost operator+(LexCost a, LexCost b) { return {a.forbidden + b.forbidden, a.cost + b.cost}; }
LexCost operator-(LexCost a, LexCost b) { return {a.forbidden - b.forbidden, a.cost - b.cost}; }
LexCost& operator+=(LexCost& a, LexCost b) { return a = a + b; }
LexCost& operator-=(LexCost& a, LexCost b) { return a = a - b; }
bool operator<(LexCost a, LexCost b) {
  return a.forbidden < b.forbidden || (a.forbidden == b.forbidden && a.cost < b.cost);
}

constexpr LexCost kInfinite = {std::numeric_limits<double>::infinity(),
                               std::numeric_limits<double>::infinity()};

// Dense n x m matrix of LexCost with n <= m, 1-indexed by the solver (index 0 unused).
class LexMatrix {
 public:
  LexMatrix(int n, int m) : m_(m), data_(static_cast<size_t>(n) * m) {}
  LexCost& at(int i, int j) { return data_[static_cast<size_t>(i - 1) * m_ + (j - 1)]; }
  const LexCost& at(int i, int j) const { return data_[static_cast<size_t>(i - 1) * m_ + (j - 1)]; }

 private:
  int m_;
  std::vector<LexCost> data_;
};

// Shortest augmenting paths with potentials for n <= m: returns, for each column 1..m, its row
// 1..n or 0 (index 0 of the result is scratch).
std::vector<int> SolveWide(const LexMatrix& a, int n, int m) {
  std::vector<LexCost> u(n + 1), v(m + 1), min_v(m + 1);
  std::vector<int> row_of_col(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::fill(min_v.begin(), min_v.end(), kInfinite);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = row_of_col[j0];
      LexCost delta = kInfinite;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const LexCost reduced = a.at(i0, j) - u[i0] - v[j];
        if (reduced < min_v[j]) {
          min_v[j] = reduced;
          way[j] = j0;
        }
        if (min_v[j] < delta) {
          delta = min_v[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_v[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  return row_of_col;
}

bool IsForbidden(double c, const HungarianOptions& options) {
  return c == kForbidden || c > options.max_cost;
}

template <typename CostAt>
absl::StatusOr<Assignment> Solve(int rows, int cols, const CostAt& cost_at,
                                 const HungarianOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (rows < 0 || cols < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("assignment: negative matrix size ", rows, " x ", cols));
  }
  Assignment result;
  result.row_to_col.assign(rows, -1);
  result.col_to_row.assign(cols, -1);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double c = cost_at(i, j);
      if (std::isnan(c)) {
        return absl::InvalidArgumentError(
            absl::StrCat("assignment: cost(", i, ", ", j, ") is NaN"));
      }
      if (c == -std::numeric_limits<double>::infinity()) {
        return absl::InvalidArgumentError(
            absl::StrCat("assignment: cost(", i, ", ", j, ") is -infinity"));
      }
      if (IsForbidden(c, options)) ++result.num_forbidden;
    }
  }
  if (rows == 0 || cols == 0) return result;

  // The solver wants n <= m: transpose a tall matrix.
  const bool transposed = rows > cols;
  const int n = transposed ? cols : rows;
  const int m = transposed ? rows : cols;
  LexMatrix a(n, m);
  for (int i = 1; i <= n; ++i) {
    for (int j = 1; j <= m; ++j) {
      const double c = transposed ? cost_at(j - 1, i - 1) : cost_at(i - 1, j - 1);
      a.at(i, j) = IsForbidden(c, options) ? LexCost{1.0, 0.0} : LexCost{0.0, c};
    }
  }
  const std::vector<int> row_of_col = SolveWide(a, n, m);
  for (int j = 1; j <= m; ++j) {
    if (row_of_col[j] == 0) continue;
    const int row = transposed ? j - 1 : row_of_col[j] - 1;
    const int col = transposed ? row_of_col[j] - 1 : j - 1;
    const double c = cost_at(row, col);
    if (IsForbidden(c, options)) continue;  // only used where no allowed pair was left
    result.row_to_col[row] = col;
    result.col_to_row[col] = row;
    result.total_cost += c;
    ++result.num_assigned;
  }
  return result;
}

}  // namespace

absl::Status HungarianOptions::Validate() const {
  if (std::isnan(max_cost)) return absl::InvalidArgumentError("assignment: max_cost is NaN");
  return absl::OkStatus();
}

absl::StatusOr<Assignment> SolveAssignment(const Eigen::MatrixXd& cost,
                                           const HungarianOptions& options) {
  return Solve(
      static_cast<int>(cost.rows()), static_cast<int>(cost.cols()),
      [&cost](int i, int j) { return cost(i, j); }, options);
}

absl::StatusOr<Assignment> SolveAssignment(int rows, int cols, absl::Span<const double> cost,
                                           const HungarianOptions& options) {
  if (rows < 0 || cols < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("assignment: negative matrix size ", rows, " x ", cols));
  }
  if (static_cast<int64_t>(rows) * cols != static_cast<int64_t>(cost.size())) {
    return absl::InvalidArgumentError(absl::StrCat(
        "assignment: ", cost.size(), " costs given for a ", rows, " x ", cols, " matrix"));
  }
  return Solve(
      rows, cols, [&cost, cols](int i, int j) { return cost[static_cast<size_t>(i) * cols + j]; },
      options);
}

}  // namespace orchard::assignment
