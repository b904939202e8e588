// The report's figures (sim/plot.h): return histograms, a law's coefficients on the
// power-of-two grid, sweeps over categories and grouped bars, drawn with the same rules as
// every other figure (plot.cpp); each carries its data inline.
#include "sim/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <tuple>

namespace shiftlaw::sim {

namespace {

/// The q-quantile of sorted, non-empty values, linear between order statistics (numpy's
/// default, so a bin count can be checked by hand).
double quantile(const std::vector<double>& sorted, double q) {
  double pos = q * static_cast<double>(sorted.size() - 1);
  size_t i = static_cast<size_t>(pos);
  double frac = pos - static_cast<double>(i);
  return i + 1 < sorted.size() ? sorted[i] + frac * (sorted[i + 1] - sorted[i]) : sorted[i];
}

/// Freedman-Diaconis over `pooled` (sorted, non-empty), n of the largest series (each
/// histogram holds one series), clipped so a few outliers neither blur nor shred it.
size_t binCount(const std::vector<double>& pooled, size_t n) {
  constexpr double kMin = 10, kMax = 60;
  double iqr = quantile(pooled, 0.75) - quantile(pooled, 0.25);
  double span = pooled.back() - pooled.front();
  if (!(iqr > 0) || !(span > 0)) return static_cast<size_t>(kMin);
  double width = 2 * iqr / std::cbrt(static_cast<double>(n));
  return static_cast<size_t>(std::clamp(std::ceil(span / width), kMin, kMax));
}

/// A CSV value; gnuplot reads "NaN" as undefined (the row is left out, a line breaks).
std::string csvValue(double v) {
  return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string("NaN");
}

/// A CSV header field: a comma would shift the columns.
std::string csvName(std::string name) {
  std::replace(name.begin(), name.end(), ',', ';');
  return name;
}

/// `categories` as rows "index,value per series" (NaN: missing).
std::string categoryCsv(const std::vector<std::string>& categories,
                        const std::vector<Series>& series) {
  std::string csv = "category";
  for (const auto& s : series)
    csv += "," + csvName(s.name);
  csv += "\n";
  for (size_t j = 0; j < categories.size(); ++j) {
    csv += std::to_string(j);
    for (const auto& s : series)
      csv += "," + csvValue(j < s.values.size() ? s.values[j] : NAN);
    csv += "\n";
  }
  return csv;
}

} // namespace

Figure histogramFigure(const std::string& title, const std::string& xlabel,
                       const std::vector<Series>& series) {
  std::vector<double> pooled;
  size_t largest = 1;
  for (const auto& s : series) {
    size_t before = pooled.size();
    std::copy_if(s.values.begin(), s.values.end(), std::back_inserter(pooled),
                 [](double v) { return std::isfinite(v); });
    largest = std::max(largest, pooled.size() - before);
  }
  std::sort(pooled.begin(), pooled.end());
  double lo = pooled.empty() ? 0 : pooled.front(), hi = pooled.empty() ? 1 : pooled.back();
  if (!(hi > lo)) lo -= 0.5, hi += 0.5; // one value: a unit-wide range around it
  size_t bins = pooled.empty() ? 10 : binCount(pooled, largest);
  std::vector<std::vector<size_t>> counts(series.size(), std::vector<size_t>(bins, 0));
  for (size_t k = 0; k < series.size(); ++k)
    for (double v : series[k].values)
      if (std::isfinite(v)) {
        double at = (v - lo) / (hi - lo) * static_cast<double>(bins);
        ++counts[k][std::min(static_cast<size_t>(std::max(at, 0.0)), bins - 1)]; // max in the last
      }
  auto edge = [&](size_t i) {
    return i == bins ? hi : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(bins);
  };
  // Steps draw across to the next row's x: a zero row at each end closes the outline.
  std::string csv = "edge", zeros;
  for (const auto& s : series) {
    csv += "," + csvName(s.name);
    zeros += ",0";
  }
  csv += "\n" + csvValue(edge(0)) + zeros + "\n";
  for (size_t i = 0; i < bins; ++i) {
    csv += csvValue(edge(i));
    for (const auto& c : counts)
      csv += fmt::format(",{}", c[i]);
    csv += "\n";
  }
  csv += csvValue(edge(bins)) + zeros + "\n";
  Figure fig;
  fig.title = title;
  fig.xlabel = xlabel;
  fig.yrange = "[0:*]";
  fig.panelHeight = 420;
  fig.data["$histogram"] = csv;
  PlotPanel p{"episodes [-]", {}};
  for (size_t k = 0; k < series.size(); ++k) {
    PlotCurve c{"$histogram", "1", std::to_string(k + 2), series[k].name, "", paletteColor(k)};
    c.style = PlotStyle::Steps;
    p.curves.push_back(c);
  }
  fig.panels.push_back(p);
  return fig;
}

Figure coefficientFigure(const std::string& title, const std::vector<CoefficientTerm>& terms) {
  Figure fig;
  fig.title = title;
  fig.xlabel = "monomial";
  std::string csv = "term,value,implemented\n";
  double top = -1e300, bottom = 1e300;
  for (size_t i = 0; i < terms.size(); ++i) {
    fig.xticLabels.push_back(terms[i].monomial);
    csv += fmt::format("{},{},{}\n", i, csvValue(terms[i].value), csvValue(terms[i].implemented));
    for (double c : {terms[i].value, terms[i].implemented})
      if (c != 0 && std::isfinite(c)) {
        top = std::max(top, std::log2(std::abs(c)));
        bottom = std::min(bottom, std::log2(std::abs(c)));
      }
  }
  // A tic and grid line at every power of two (the SBQ grid), some 16 pixels apart; only a
  // range too wide for any page (over 75 powers) thins them.
  double powers = top >= bottom ? top - bottom + 2 : 2;
  fig.panelHeight = static_cast<int>(std::clamp(16 * powers, 420.0, 1200.0));
  fig.ytics = powers <= 75 ? 1 : std::ceil(powers / 75);
  fig.data["$coefficients"] = csv;
  PlotPanel p{"log2 |coefficient| [-]", {}};
  // Open rings for float, smaller dots for implemented: a dot inside its ring is a match.
  for (auto [column, kind, pt, ps] : {std::tuple{2, "float", 6, 2.0}, {3, "implemented", 7, 1.1}})
    for (bool positive : {true, false}) {
      std::string y = fmt::format("${0} {1} 0 ? log({2}${0})/log(2) : 1/0", column,
                                  positive ? ">" : "<", positive ? "" : "-");
      PlotCurve c{"$coefficients",
                  "1",
                  y,
                  fmt::format("{}, {}", kind, positive ? "c > 0" : "c < 0"),
                  "",
                  paletteColor(positive ? 0 : 1)};
      c.style = PlotStyle::Points;
      c.pointType = pt;
      c.pointSize = ps;
      p.curves.push_back(c);
    }
  fig.panels.push_back(p);
  return fig;
}

Figure categoryFigure(const std::string& title, const std::string& xlabel,
                      const std::string& ylabel, const std::vector<std::string>& categories,
                      const std::vector<Series>& series) {
  Figure fig;
  fig.title = title;
  fig.xlabel = xlabel;
  fig.xticLabels = categories;
  fig.panelHeight = 420;
  fig.data["$categories"] = categoryCsv(categories, series);
  PlotPanel p{ylabel, {}};
  // Each series its own marker too, so the lines stay apart in grey print.
  constexpr int kMarkers[] = {7, 5, 9, 13, 11};
  for (size_t k = 0; k < series.size(); ++k) {
    PlotCurve c{"$categories", "1", std::to_string(k + 2), series[k].name, "", paletteColor(k)};
    c.style = PlotStyle::LinesPoints;
    c.pointType = kMarkers[k % std::size(kMarkers)];
    p.curves.push_back(c);
  }
  fig.panels.push_back(p);
  return fig;
}

Figure barFigure(const std::string& title, const std::string& ylabel,
                 const std::vector<std::string>& categories, const std::vector<Series>& series,
                 bool logScale) {
  Figure fig;
  fig.title = title;
  fig.xticLabels = categories;
  fig.logY = logScale;
  fig.panelHeight = 420;
  // Rows "index, value per series, text per series": the printed values are formatted here,
  // integers whole and others to 4 digits; a bar not drawn has no text.
  size_t m = series.size();
  std::string csv = "category";
  for (const auto& s : series)
    csv += "," + csvName(s.name);
  for (const auto& s : series)
    csv += "," + csvName(s.name) + " text";
  csv += "\n";
  double maxValue = 0, minPositive = 0;
  for (size_t j = 0; j < categories.size(); ++j) {
    std::string values, texts;
    for (const auto& s : series) {
      double v = j < s.values.size() ? s.values[j] : NAN;
      bool drawn = std::isfinite(v) && (!logScale || v > 0);
      values += "," + (drawn ? csvValue(v) : std::string("NaN"));
      texts += !drawn               ? std::string(",")
               : v == std::round(v) ? fmt::format(",{:.0f}", v)
                                    : fmt::format(",{:.4g}", v);
      if (!drawn) continue;
      maxValue = std::max(maxValue, v);
      if (v > 0 && (minPositive == 0 || v < minPositive)) minPositive = v;
    }
    csv += std::to_string(j) + values + texts + "\n";
  }
  fig.data["$bars"] = csv;
  // Room above the tallest bar for its value; on a log axis every bar at least a factor 2 tall.
  if (!logScale)
    fig.yrange = fmt::format("[0:{:g}]", maxValue > 0 ? maxValue * 1.15 : 1);
  else if (minPositive > 0)
    fig.yrange = fmt::format("[{:g}:{:g}]", std::pow(10, std::floor(std::log10(minPositive / 2))),
                             maxValue * 4);
  PlotPanel p{ylabel, {}};
  double width = 0.8 / static_cast<double>(std::max<size_t>(m, 1));
  for (size_t k = 0; k < m; ++k) {
    double offset = (static_cast<double>(k) - static_cast<double>(m - 1) / 2) * width;
    std::string x = fmt::format("$1{:+g}", offset);
    PlotCurve bar{"$bars", x, std::to_string(k + 2), series[k].name, "", paletteColor(k)};
    bar.style = PlotStyle::Boxes;
    bar.z = fmt::format("{:g}", width);
    PlotCurve text{"$bars", x, std::to_string(k + 2), "", "", ""};
    text.style = PlotStyle::Labels;
    text.z = fmt::format("strcol({})", m + k + 2);
    p.curves.push_back(bar);
    p.curves.push_back(text);
  }
  fig.panels.push_back(p);
  return fig;
}

} // namespace shiftlaw::sim
