// SPDX-License-Identifier: MIT
// A 2-D thin-plate spline: the smoothest warp of the plane through given point pairs.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace player {

/// f(p) = a0 + a1 x + a2 y + sum_i w_i U(|p - c_i|), U(r) = r^2 log r, per output coordinate.
/// `regularisation` > 0 trades exactness for smoothness (in squared input units).
class ThinPlateSpline {
public:
    ThinPlateSpline(const std::vector<Eigen::Vector2d>& from,
                    const std::vector<Eigen::Vector2d>& to, double regularisation)
        : centres_(from) {
        const auto n = static_cast<Eigen::Index>(from.size());
        Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n + 3, n + 3);
        Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n + 3, 2);
        for (Eigen::Index i = 0; i < n; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            for (Eigen::Index j = 0; j < n; ++j) {
                a(i, j) = kernel((from[ui] - from[static_cast<std::size_t>(j)]).norm());
            }
            a(i, i) += regularisation;
            a(i, n) = 1;
            a(i, n + 1) = from[ui].x();
            a(i, n + 2) = from[ui].y();
            a(n, i) = 1;
            a(n + 1, i) = from[ui].x();
            a(n + 2, i) = from[ui].y();
            b(i, 0) = to[ui].x();
            b(i, 1) = to[ui].y();
        }
        coeffs_ = a.fullPivLu().solve(b);
    }

    [[nodiscard]] Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
        const auto n = static_cast<Eigen::Index>(centres_.size());
        Eigen::Vector2d out = coeffs_.row(n).transpose() + coeffs_.row(n + 1).transpose() * p.x() +
                              coeffs_.row(n + 2).transpose() * p.y();
        for (Eigen::Index i = 0; i < n; ++i) {
            out += coeffs_.row(i).transpose() *
                   kernel((p - centres_[static_cast<std::size_t>(i)]).norm());
        }
        return out;
    }

private:
    static double kernel(double r) { return r > 1e-12 ? r * r * std::log(r) : 0.0; }
    std::vector<Eigen::Vector2d> centres_;
    Eigen::MatrixXd coeffs_;
};

}  // namespace player
