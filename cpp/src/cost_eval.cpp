// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluation of C_t and of its analytic gradient on a point array.
#include <cmath>

#include "mbtopo/cost.hpp"
#include "mbtopo/errors.hpp"

namespace mbtopo {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

// One-sided three-point tangent at a curve end, pointing into the curve.
inline void end_tangent(const double* xc, int64_t p, bool start, double& tx, double& ty) {
  const double* a = start ? xc : xc + 2 * (p - 1);
  const double* b = start ? xc + 2 : xc + 2 * (p - 2);
  const double* c = start ? xc + 4 : xc + 2 * (p - 3);
  tx = -3.0 * a[0] + 4.0 * b[0] - c[0];
  ty = -3.0 * a[1] + 4.0 * b[1] - c[1];
}
}  // namespace

double CostModel::length(const double* x, int64_t c) const {
  const double* q = x + c * t_.p * 2;
  double l = 0.0;
  for (int64_t j = 0; j + 1 < t_.p; ++j) {
    double dx = q[2 * j + 2] - q[2 * j], dy = q[2 * j + 3] - q[2 * j + 1];
    l += std::sqrt(dx * dx + dy * dy);
  }
  return l;
}

void CostModel::scales(const double* x, std::vector<double>& abar, std::vector<double>& bbar) const {
  const int64_t p = t_.p;
  abar.assign(t_.nc, 0.0);
  bbar.assign(t_.nc, 0.0);
  for (int64_t i : interior_) {
    const double* xi = x + i * p * 2;
    for (int k = 0; k < 2; ++k) {
      const Opposite& o = opp_[i][k];
      const double* xo = x + o.curve * p * 2;
      double s = 0.0;
      for (int64_t j = 0; j < p; ++j) {
        int64_t m = o.flip ? p - 1 - j : j;
        double dx = xi[2 * j] - xo[2 * m], dy = xi[2 * j + 1] - xo[2 * m + 1];
        s += std::sqrt(dx * dx + dy * dy);
      }
      (k == 0 ? abar : bbar)[i] = s / double(p);
    }
    if (!(abar[i] > 0.0) || !(bbar[i] > 0.0))
      throw TopologyError("interior curve " + std::to_string(i) + " coincides with an opposite side (mean distance 0)");
  }
}

CurveTerm CostModel::curve_term(const double* x, int64_t i, double abar, double bbar, double li,
                                double la, double lb, Expansion e) const {
  const int64_t p = t_.p;
  const double* xi = x + i * p * 2;
  double sum[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    const Opposite& o = opp_[i][k];
    const double* xo = x + o.curve * p * 2;
    double d0 = 0, d1 = 0, s = 0;
    for (int64_t j = 0; j < p; ++j) {
      int64_t m = o.flip ? p - 1 - j : j;
      double dx = xi[2 * j] - xo[2 * m], dy = xi[2 * j + 1] - xo[2 * m + 1];
      double d = std::sqrt(dx * dx + dy * dy);
      if (j >= 2) {
        double A = d - 2.0 * d1 + d0;
        s += A * A;
      }
      d0 = d1;
      d1 = d;
    }
    sum[k] = s;
  }
  CurveTerm r;
  double wa = bbar / (abar + bbar), wb = abar / (abar + bbar);
  r.cs = wa * sum[0] / (abar * abar) + wb * sum[1] / (bbar * bbar);
  r.ce = expansion_term(li, la, abar, e) + expansion_term(li, lb, bbar, e);
  return r;
}

void CostModel::corner_turn(const double* x, const Corner& k, const double* etan, double& cross, double& dot) const {
  const int64_t p = t_.p;
  double ux, uy, wx, wy;
  if (k.out_exact) {
    ux = etan ? etan[4 * k.c_out + 2 * (k.out_start ? 0 : 1)] : k.out_t[0];
    uy = etan ? etan[4 * k.c_out + 2 * (k.out_start ? 0 : 1) + 1] : k.out_t[1];
  } else {
    end_tangent(x + k.c_out * p * 2, p, k.out_start, ux, uy);
  }
  if (k.in_exact) {
    wx = etan ? etan[4 * k.c_in + 2 * (k.in_start ? 0 : 1)] : k.in_t[0];
    wy = etan ? etan[4 * k.c_in + 2 * (k.in_start ? 0 : 1) + 1] : k.in_t[1];
  } else {
    end_tangent(x + k.c_in * p * 2, p, k.in_start, wx, wy);
  }
  cross = ux * wy - uy * wx;
  dot = ux * wx + uy * wy;
}

double CostModel::corner_theta(const double* x, const Corner& k, const double* etan) const {
  double cross, dot;
  corner_turn(x, k, etan, cross, dot);
  double th = std::atan2(cross, dot);
  if (th < 0.0) th += 2.0 * kPi;
  return th;
}

double CostModel::corner_cost(double theta, double target, bool degrees, double eps) const {
  double d = theta - target;
  if (degrees) d *= kDeg;
  if (eps <= 0.0) return std::pow(std::fabs(d), 1.1);
  return std::pow(d * d + eps * eps, 0.55) - std::pow(eps, 1.1);
}

CostModel::Totals CostModel::evaluate(const double* x, const CostWeights& w, const std::vector<double>& abar,
                                      const std::vector<double>& bbar, double eps, std::vector<double>* ccs,
                                      std::vector<double>* cce, std::vector<double>* kcost,
                                      std::vector<double>* ktheta, const double* etan) const {
  std::vector<double> len(t_.nc);
  for (int64_t c = 0; c < t_.nc; ++c) len[c] = length(x, c);
  Totals t;
  if (ccs) ccs->assign(t_.nc, 0.0);
  if (cce) cce->assign(t_.nc, 0.0);
  for (int64_t i : interior_) {
    CurveTerm r = curve_term(x, i, abar[i], bbar[i], len[i], len[opp_[i][0].curve], len[opp_[i][1].curve],
                             w.expansion);
    t.cs += r.cs;
    t.ce += r.ce;
    if (ccs) (*ccs)[i] = r.cs;
    if (cce) (*cce)[i] = r.ce;
  }
  if (kcost) kcost->assign(corners_.size(), 0.0);
  if (ktheta) ktheta->assign(corners_.size(), 0.0);
  for (size_t k = 0; k < corners_.size(); ++k) {
    double th = corner_theta(x, corners_[k], etan);
    double cv = corner_cost(th, corners_[k].target, w.degrees, eps);
    t.cv += cv;
    if (kcost) (*kcost)[k] = cv;
    if (ktheta) (*ktheta)[k] = th;
  }
  t.total = w.kv * t.cv + w.ks * t.cs + w.ke * t.ce;
  return t;
}

double CostModel::gradient(const double* x, const CostWeights& w, const std::vector<double>& abar,
                           const std::vector<double>& bbar, double eps, double* g, const double* etan) const {
  const int64_t p = t_.p, nc = t_.nc;
  std::fill(g, g + nc * p * 2, 0.0);
  std::vector<double> len(nc);
  for (int64_t c = 0; c < nc; ++c) len[c] = length(x, c);
  // d length / d x, accumulated with factor f into g.
  auto add_length_grad = [&](int64_t c, double f) {
    const double* q = x + c * p * 2;
    double* gq = g + c * p * 2;
    for (int64_t j = 0; j + 1 < p; ++j) {
      double dx = q[2 * j + 2] - q[2 * j], dy = q[2 * j + 3] - q[2 * j + 1];
      double l = std::sqrt(dx * dx + dy * dy);
      if (l == 0.0) continue;
      double tx = f * dx / l, ty = f * dy / l;
      gq[2 * j] -= tx;
      gq[2 * j + 1] -= ty;
      gq[2 * j + 2] += tx;
      gq[2 * j + 3] += ty;
    }
  };
  double value = 0.0;
  std::vector<double> d(p), A(p), ux(p), uy(p);
  for (int64_t i : interior_) {
    const double* xi = x + i * p * 2;
    double* gi = g + i * p * 2;
    const double ab = abar[i], bb = bbar[i];
    const double scale[2] = {w.ks * (bb / (ab + bb)) / (ab * ab), w.ks * (ab / (ab + bb)) / (bb * bb)};
    const double sep[2] = {ab, bb};
    for (int k = 0; k < 2; ++k) {
      const Opposite& o = opp_[i][k];
      const double* xo = x + o.curve * p * 2;
      double* go = g + o.curve * p * 2;
      for (int64_t j = 0; j < p; ++j) {
        int64_t m = o.flip ? p - 1 - j : j;
        double dx = xi[2 * j] - xo[2 * m], dy = xi[2 * j + 1] - xo[2 * m + 1];
        d[j] = std::sqrt(dx * dx + dy * dy);
        ux[j] = d[j] > 0 ? dx / d[j] : 0.0;
        uy[j] = d[j] > 0 ? dy / d[j] : 0.0;
      }
      double s = 0.0;
      for (int64_t j = 0; j < p; ++j) {
        A[j] = (j >= 1 && j + 1 < p) ? d[j + 1] - 2.0 * d[j] + d[j - 1] : 0.0;
        s += A[j] * A[j];
      }
      value += scale[k] * s;
      for (int64_t j = 0; j < p; ++j) {
        double gk = 2.0 * scale[k] *
                    ((j >= 1 ? A[j - 1] : 0.0) - 2.0 * A[j] + (j + 1 < p ? A[j + 1] : 0.0));
        int64_t m = o.flip ? p - 1 - j : j;
        gi[2 * j] += gk * ux[j];
        gi[2 * j + 1] += gk * uy[j];
        go[2 * m] -= gk * ux[j];
        go[2 * m + 1] -= gk * uy[j];
      }
      // C_e: (l - lo)^2 / (l * sep)
      double dl = 0, dlo = 0;
      value += w.ke * expansion_term(len[i], len[o.curve], sep[k], w.expansion, &dl, &dlo);
      if (w.ke != 0.0) {
        add_length_grad(i, w.ke * dl);
        add_length_grad(o.curve, w.ke * dlo);
      }
    }
  }
  for (const Corner& k : corners_) {
    double th = corner_theta(x, k, etan);
    value += w.kv * corner_cost(th, k.target, w.degrees, eps);
    if (w.kv == 0.0) continue;
    double dd = th - k.target, f = 1.0;
    if (w.degrees) {
      dd *= kDeg;
      f = kDeg;
    }
    double dcdth;
    if (eps > 0.0) {
      dcdth = 1.1 * std::pow(dd * dd + eps * eps, -0.45) * dd * f;
    } else {
      dcdth = dd == 0.0 ? 0.0 : 1.1 * std::pow(std::fabs(dd), 0.1) * (dd > 0 ? 1.0 : -1.0) * f;
    }
    dcdth *= w.kv;
    double u[2], v[2];
    if (k.out_exact) {
      u[0] = etan ? etan[4 * k.c_out + 2 * (k.out_start ? 0 : 1)] : k.out_t[0];
      u[1] = etan ? etan[4 * k.c_out + 2 * (k.out_start ? 0 : 1) + 1] : k.out_t[1];
    } else {
      end_tangent(x + k.c_out * p * 2, p, k.out_start, u[0], u[1]);
    }
    if (k.in_exact) {
      v[0] = etan ? etan[4 * k.c_in + 2 * (k.in_start ? 0 : 1)] : k.in_t[0];
      v[1] = etan ? etan[4 * k.c_in + 2 * (k.in_start ? 0 : 1) + 1] : k.in_t[1];
    } else {
      end_tangent(x + k.c_in * p * 2, p, k.in_start, v[0], v[1]);
    }
    double uu = u[0] * u[0] + u[1] * u[1], vv = v[0] * v[0] + v[1] * v[1];
    if (uu == 0.0 || vv == 0.0) continue;
    // theta = arg(w) - arg(u)
    double gu[2] = {dcdth * u[1] / uu, -dcdth * u[0] / uu};
    double gw[2] = {-dcdth * v[1] / vv, dcdth * v[0] / vv};
    auto scatter = [&](int64_t c, bool start, const double* gt) {
      double* gc = g + c * p * 2;
      const int64_t j0 = start ? 0 : p - 1, j1 = start ? 1 : p - 2, j2 = start ? 2 : p - 3;
      for (int a = 0; a < 2; ++a) {
        gc[2 * j0 + a] += -3.0 * gt[a];
        gc[2 * j1 + a] += 4.0 * gt[a];
        gc[2 * j2 + a] += -1.0 * gt[a];
      }
    };
    if (!k.out_exact) scatter(k.c_out, k.out_start, gu);  // a given tangent does not depend on x
    if (!k.in_exact) scatter(k.c_in, k.in_start, gw);
  }
  return value;
}

}  // namespace mbtopo
