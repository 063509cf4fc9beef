// RenderDendrogram (plot.h): an hclust tree as U-shaped links, with the classes of a cut.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "analysis/plot.h"
#include "analysis/plot_axes.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::analysis::plot {
namespace {

/// Where the tree's nodes stand across the plot, in slots 0..n-1: the leaves from the order,
/// each merge at the mean of its children; and the range of the heights.
struct TreeSlots {
  std::vector<double> leaf, merge;
  double min_height = 0, max_height = 0;
};

/// Checks the tree against R's hclust convention (InputError naming the figure) while placing
/// its nodes.
TreeSlots PlaceTree(const DendrogramPlot& plot) {
  const Dendrogram& tree = plot.tree;
  const std::size_t n = tree.order.size();
  auto fail = [&](const std::string& what) {
    throw core::InputError("dendrogram '" + plot.title + "': " + what);
  };
  if (n == 0) fail("no leaves");
  if (!tree.labels.empty() && tree.labels.size() != n) fail("labels and order differ in length");
  if (tree.merge.size() != n - 1 || tree.height.size() != n - 1) {
    fail(core::Format("%zu leaves need %zu merges and heights, got %zu and %zu", n, n - 1,
                      tree.merge.size(), tree.height.size()));
  }
  TreeSlots slots;
  // Leaf x positions (in slots 0..n-1) from the order; each merge at the mean of its children.
  std::vector<double>& leaf_slot = slots.leaf;
  leaf_slot.assign(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const int leaf = tree.order[k];
    if (leaf < 1 || leaf > static_cast<int>(n) || leaf_slot[leaf - 1] >= 0) {
      fail("order is not a permutation of 1..n");
    }
    leaf_slot[leaf - 1] = static_cast<double>(k);
  }
  std::vector<double>& merge_slot = slots.merge;
  merge_slot.resize(n - 1);
  auto child_slot = [&](int child, std::size_t row) {
    if (child < 0 && -child <= static_cast<int>(n)) return leaf_slot[-child - 1];
    if (child > 0 && child <= static_cast<int>(row)) return merge_slot[child - 1];
    fail(core::Format("merge row %zu refers to %d", row + 1, child));
    return 0.0;
  };
  double max_height = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!std::isfinite(tree.height[i])) fail(core::Format("height %zu is not finite", i + 1));
    merge_slot[i] = (child_slot(tree.merge[i][0], i) + child_slot(tree.merge[i][1], i)) / 2;
    max_height = std::max(max_height, tree.height[i]);
  }
  if (plot.cut_height) max_height = std::max(max_height, *plot.cut_height);
  double min_height = 0;
  for (double h : tree.height) min_height = std::min(min_height, h);
  slots.min_height = min_height;
  slots.max_height = max_height;
  return slots;
}

/// The classes below the cut (R's cutree(h)): a merge is kept when its height and those of the
/// merges inside it are ≤ the cut; class roots are kept merges whose parent is not kept. Each
/// merge's class (-1 above the cut), and "k classes".
struct CutClasses {
  std::vector<int> merge_class;
  std::string text;
};

CutClasses ClassesBelowCut(const Dendrogram& tree, const std::vector<double>& merge_slot,
                           double cut_height) {
  const std::size_t n = tree.order.size();
  CutClasses out;
  std::vector<int>& merge_class = out.merge_class;
  merge_class.assign(n - 1, -1);
  std::vector<bool> kept(n - 1);
  std::vector<int> parent(n - 1, -1);
  int merges_kept = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    kept[i] = tree.height[i] <= cut_height;
    for (int child : tree.merge[i]) {
      if (child > 0) {
        kept[i] = kept[i] && kept[child - 1];
        parent[child - 1] = static_cast<int>(i);
      }
    }
    merges_kept += kept[i] ? 1 : 0;
  }
  // Colour the class roots from left to right; their members inherit the colour (parents
  // come after their children in `merge`, so walk it backwards).
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (kept[i] && (parent[i] < 0 || !kept[parent[i]])) roots.push_back(i);
  }
  std::sort(roots.begin(), roots.end(),
            [&](std::size_t a, std::size_t b) { return merge_slot[a] < merge_slot[b]; });
  for (std::size_t r = 0; r < roots.size(); ++r) merge_class[roots[r]] = static_cast<int>(r);
  for (std::size_t i = n - 1; i-- > 0;) {
    if (kept[i] && merge_class[i] < 0) merge_class[i] = merge_class[parent[i]];
  }
  const int classes = static_cast<int>(n) - merges_kept;
  out.text = core::Format("%d %s", classes, classes == 1 ? "class" : "classes");
  return out;
}

}  // namespace

std::string RenderDendrogram(const DendrogramPlot& plot) {
  const Dendrogram& tree = plot.tree;
  const std::size_t n = tree.order.size();
  const TreeSlots slots = PlaceTree(plot);
  const std::vector<double>& leaf_slot = slots.leaf;
  const std::vector<double>& merge_slot = slots.merge;
  std::vector<std::string> labels = tree.labels;
  if (labels.empty()) {
    for (std::size_t i = 1; i <= n; ++i) labels.push_back(std::to_string(i));
  }
  CutClasses cut;
  cut.merge_class.assign(n - 1, -1);
  if (plot.cut_height) cut = ClassesBelowCut(tree, merge_slot, *plot.cut_height);
  const std::string& cut_classes = cut.text;

  const Ticks ticks = NiceTicks(
      slots.min_height,
      slots.max_height > slots.min_height ? slots.max_height : slots.min_height + 1, false);
  const double step = (plot.width - kMinLeft - kRight) / static_cast<double>(n);
  const double widest_leaf = WidestLabel(labels, kTickSize);
  const bool rotate_leaves = widest_leaf > step - 4;
  const std::string cut_label = plot.cut_height ? "h = " + CompactLabel(*plot.cut_height) : "";

  Frame f;
  f.left = LeftFor(TickLabels(ticks));
  f.right = plot.width - kRight -
            (plot.cut_height
                 ? 6 + std::max(TextWidth(cut_label, kTickSize), TextWidth(cut_classes, kTickSize))
                 : 0);
  f.top = kTop;
  f.bottom = plot.height - (rotate_leaves ? 16 + widest_leaf : 28);
  f.x_lo = -0.5;
  f.x_hi = static_cast<double>(n) - 0.5;
  f.y_lo = ticks.values.front();
  f.y_hi = ticks.values.back();

  Svg svg(plot.width, plot.height, plot.title);
  svg.Title(plot.width / 2.0, plot.title, plot.width - 16);
  DrawYAxis(svg, f, ticks, plot.y_label);

  auto child_point = [&](int child) {
    if (child < 0) return std::array<double, 2>{f.X(leaf_slot[-child - 1]), f.Y(0)};
    return std::array<double, 2>{f.X(merge_slot[child - 1]), f.Y(tree.height[child - 1])};
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto a = child_point(tree.merge[i][0]);
    const auto b = child_point(tree.merge[i][1]);
    const char* colour =
        cut.merge_class[i] >= 0 ? Colour(static_cast<std::size_t>(cut.merge_class[i])) : "#000000";
    svg.Raw("<path class=\"link\" d=\"M" + SvgNumber(a[0]) + " " + SvgNumber(a[1]) + " V" +
            SvgNumber(f.Y(tree.height[i])) + " H" + SvgNumber(b[0]) + " V" + SvgNumber(b[1]) +
            "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/>\n");
  }
  for (std::size_t k = 0; k < n; ++k) {
    const int leaf = tree.order[k];
    const double x = f.X(static_cast<double>(k));
    if (rotate_leaves) {
      svg.RotatedText(x + CentreToBaseline(kTickSize), f.Y(0) + 6, -90, labels[leaf - 1], kTickSize,
                      "end");
    } else {
      svg.Text(x, f.Y(0) + 18, labels[leaf - 1], kTickSize, "middle");
    }
  }
  if (plot.cut_height) {
    const double y = f.Y(*plot.cut_height);
    svg.Line(f.left, y, f.right, y, "#444444", 1.2, " stroke-dasharray=\"6 4\" class=\"cut\"");
    svg.Text(f.right + 6, y - 3, cut_label, kTickSize, "start");
    svg.Text(f.right + 6, y + 3 + 0.75 * kTickSize, cut_classes, kTickSize, "start",
             " fill=\"#444444\"");
  }
  return svg.Finish();
}

}  // namespace plavis::analysis::plot
