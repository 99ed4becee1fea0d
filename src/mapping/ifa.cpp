#include "og/mapping/ifa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "og/mapping/dbscan.hpp"

namespace og {
namespace {

long long cross(const Eigen::Vector2i& o, const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
  return static_cast<long long>(a.x() - o.x()) * (b.y() - o.y()) -
         static_cast<long long>(a.y() - o.y()) * (b.x() - o.x());
}

void drawLine(MaskImage& m, Eigen::Vector2i a, const Eigen::Vector2i& b) {
  const int dx = std::abs(b.x() - a.x()), sx = a.x() < b.x() ? 1 : -1;
  const int dy = -std::abs(b.y() - a.y()), sy = a.y() < b.y() ? 1 : -1;
  int err = dx + dy;
  while (true) {
    if (m.contains(a.x(), a.y())) m(a.x(), a.y()) = 1;
    if (a == b) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      a.x() += sx;
    }
    if (e2 <= dx) {
      err += dx;
      a.y() += sy;
    }
  }
}

std::vector<double> rowMean(const FeatureMatrix& f) {
  std::vector<double> m(f.dim(), 0.0);
  if (f.rows() == 0) return m;
  for (std::size_t r = 0; r < f.rows(); ++r) {
    const auto row = f.row(r);
    for (std::size_t k = 0; k < f.dim(); ++k) m[k] += row[k];
  }
  for (double& x : m) x /= static_cast<double>(f.rows());
  return m;
}

double dotFD(std::span<const float> a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += static_cast<double>(a[k]) * b[k];
  return s;
}

double dotDD(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

// Σ_k softmax(scale · score)_k · f_k.
std::vector<float> weightedSum(const FeatureMatrix& f, const std::vector<double>& score,
                               double scale) {
  const double top = *std::max_element(score.begin(), score.end());
  std::vector<double> w(score.size());
  double total = 0;
  for (std::size_t k = 0; k < score.size(); ++k) total += (w[k] = std::exp(scale * (score[k] - top)));
  std::vector<double> acc(f.dim(), 0.0);
  for (std::size_t r = 0; r < f.rows(); ++r) {
    const auto row = f.row(r);
    for (std::size_t k = 0; k < f.dim(); ++k) acc[k] += w[r] / total * row[k];
  }
  return {acc.begin(), acc.end()};
}

}  // namespace

std::vector<Eigen::Vector2i> convexHull(std::vector<Eigen::Vector2i> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() <= 1) return pts;
  std::vector<Eigen::Vector2i> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

MaskImage fillConvexPolygon(std::span<const Eigen::Vector2i> hull, int width, int height) {
  MaskImage m(width, height, 0);
  if (hull.empty()) return m;
  const std::size_t n = hull.size();
  if (n >= 3) {
    int ymin = hull[0].y(), ymax = hull[0].y();
    for (const auto& p : hull) {
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
    ymin = std::max(ymin, 0);
    ymax = std::min(ymax, height - 1);
    for (int y = ymin; y <= ymax; ++y) {
      // The row's crossing of the convex polygon, from every edge that spans it.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::size_t e = 0; e < n; ++e) {
        const Eigen::Vector2i& a = hull[e];
        const Eigen::Vector2i& b = hull[(e + 1) % n];
        if ((y < a.y() && y < b.y()) || (y > a.y() && y > b.y())) continue;
        if (a.y() == b.y()) {
          lo = std::min(lo, static_cast<double>(std::min(a.x(), b.x())));
          hi = std::max(hi, static_cast<double>(std::max(a.x(), b.x())));
        } else {
          const double x = a.x() + static_cast<double>(y - a.y()) * (b.x() - a.x()) /
                                       static_cast<double>(b.y() - a.y());
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
      const int x0 = std::max(0, static_cast<int>(std::ceil(lo - 1e-9)));
      const int x1 = std::min(width - 1, static_cast<int>(std::floor(hi + 1e-9)));
      for (int x = x0; x <= x1; ++x) m(x, y) = 1;
    }
  }
  if (n == 2) {
    drawLine(m, hull[0], hull[1]);
  } else {
    for (std::size_t e = 0; e < n; ++e) drawLine(m, hull[e], hull[(e + 1) % n]);
  }
  return m;
}

std::vector<InstanceView> selectViews(std::vector<InstanceView> views, double fraction) {
  if (views.empty()) return views;
  // Stable ascending by count, then reversed: best first, ties later-first.
  std::stable_sort(views.begin(), views.end(), [](const InstanceView& a, const InstanceView& b) {
    return a.visible < b.visible;
  });
  std::reverse(views.begin(), views.end());
  const auto keep = std::max<std::size_t>(
      1, static_cast<std::size_t>(fraction * static_cast<double>(views.size())));
  views.resize(std::min(keep, views.size()));
  return views;
}

std::vector<double> viewCentre(const FeatureMatrix& views, double eps, std::size_t min_points) {
  if (views.rows() < min_points) return rowMean(views);  // no point can be core
  std::vector<std::vector<float>> rows(views.rows());
  for (std::size_t r = 0; r < views.rows(); ++r)
    rows[r].assign(views.row(r).begin(), views.row(r).end());
  const auto labels = dbscanCosine(rows, eps, min_points);
  const int best = largestCluster(labels);
  if (best < 0) return rowMean(views);
  std::vector<double> c(views.dim(), 0.0);
  std::size_t n = 0;
  for (std::size_t r = 0; r < views.rows(); ++r) {
    if (labels[r] != best) continue;
    ++n;
    const auto row = views.row(r);
    for (std::size_t k = 0; k < views.dim(); ++k) c[k] += row[k];
  }
  for (double& x : c) x /= static_cast<double>(n);
  return c;
}

std::vector<std::vector<float>> meanViewFeatures(std::span<const FeatureMatrix> views) {
  std::vector<std::vector<float>> out;
  out.reserve(views.size());
  for (const auto& v : views) {
    const auto m = rowMean(v);
    out.emplace_back(m.begin(), m.end());
  }
  return out;
}

std::vector<std::vector<float>> aggregateViewFeatures(std::span<const FeatureMatrix> views,
                                                      const IfaConfig& config) {
  const double temperature = config.temperature;
  return std::move(aggregateViewFeatures(views, config, std::span(&temperature, 1))[0]);
}

std::vector<std::vector<std::vector<float>>> aggregateViewFeatures(
    std::span<const FeatureMatrix> views, const IfaConfig& config,
    std::span<const double> temperatures) {
  const std::size_t count = views.size();
  std::vector<std::vector<std::vector<float>>> out(temperatures.size(),
                                                   std::vector<std::vector<float>>(count));
  if (count == 0) return out;
  const std::size_t dim = views[0].dim();
  for (const auto& v : views) {
    if (v.rows() == 0) throw std::invalid_argument("aggregateViewFeatures: an instance has no view");
    if (v.dim() != dim) throw std::invalid_argument("aggregateViewFeatures: dimensions differ");
  }
  std::vector<std::vector<double>> mean(count), centre(count);
#pragma omp parallel for schedule(dynamic) if (count > 4)
  for (long i = 0; i < static_cast<long>(count); ++i) {
    const auto& v = views[static_cast<std::size_t>(i)];
    mean[static_cast<std::size_t>(i)] = rowMean(v);
    centre[static_cast<std::size_t>(i)] =
        viewCentre(v, config.cluster_eps, static_cast<std::size_t>(config.cluster_min_points));
  }
  const bool paper = config.variant == "paper";
  const auto k = static_cast<std::size_t>(config.neighbour_fraction * static_cast<double>(count));
  if (!paper && (count < static_cast<std::size_t>(config.min_instances) || k == 0)) {
    // The official code takes a mean over no neighbours here (NaN); the plain mean instead.
    for (auto& at : out)
      for (std::size_t i = 0; i < count; ++i) at[i].assign(mean[i].begin(), mean[i].end());
    return out;
  }
  std::vector<double> norm(count);
  for (std::size_t i = 0; i < count; ++i) norm[i] = std::sqrt(dotDD(mean[i], mean[i]));
#pragma omp parallel for schedule(dynamic) if (count > 4)
  for (long ii = 0; ii < static_cast<long>(count); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    std::vector<std::size_t> nb;
    std::vector<double> sim(count);
    for (std::size_t j = 0; j < count; ++j) sim[j] = dotDD(mean[i], mean[j]);
    if (paper) {
      for (std::size_t j = 0; j < count; ++j) {
        if (j == i) continue;
        const double cs = norm[i] > 0 && norm[j] > 0 ? sim[j] / (norm[i] * norm[j]) : 0.0;
        if (cs >= config.neighbour_cosine) nb.push_back(j);
      }
    } else {
      for (std::size_t j = 0; j < count; ++j)
        if (j != i) nb.push_back(j);
      std::stable_sort(nb.begin(), nb.end(),
                       [&](std::size_t a, std::size_t b) { return sim[a] > sim[b]; });
      nb.resize(std::min(k, nb.size()));
    }
    const FeatureMatrix& f = views[i];
    std::vector<double> score(f.rows());
    for (std::size_t r = 0; r < f.rows(); ++r) {
      const auto row = f.row(r);
      double other = 0;
      for (std::size_t j : nb) other += dotFD(row, mean[j]);
      if (!paper && !nb.empty()) other /= static_cast<double>(nb.size());
      score[r] = dotFD(row, centre[i]) - other;
    }
    for (std::size_t t = 0; t < temperatures.size(); ++t)
      out[t][i] = weightedSum(f, score, paper ? 1.0 : temperatures[t]);
  }
  return out;
}

}  // namespace og
