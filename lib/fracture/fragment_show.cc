// `clinker fragment show IMPACT.h5`: the summary of an impact and its plots (docs/fracture.md,
// "Showing an impact"): the fragment mass distribution with the small-fragment power law, and
// slices through the sample coloured by fragment, like Fig. 4 of Mishra et al.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/command.h"
#include "core/error.h"
#include "core/gnuplot.h"
#include "core/h5.h"
#include "core/units.h"
#include "fracture/sample.h"

namespace clinker::cli {
namespace {

struct ShowOptions {
  std::string input, output, format = "svg", slice_width = "5 um";
  std::string sample;  // the sample file; default: the one named in the impact's /meta
};

// The value of `key = "..."` in the resolved TOML of /meta (the impact's own writer puts one
// key per line), or "".
std::string meta_string(const std::string& toml, const std::string& key) {
  const std::string prefix = key + " = \"";
  std::size_t at = 0;
  while ((at = toml.find(prefix, at)) != std::string::npos) {
    if (at == 0 || toml[at - 1] == '\n') {
      const std::size_t begin = at + prefix.size(), end = toml.find('"', begin);
      if (end != std::string::npos) return toml.substr(begin, end - begin);
    }
    at += prefix.size();
  }
  return {};
}

std::string terminal(const std::string& format) {
  return format == "png" ? "pngcairo size 1500,520" : "svg size 1500,520 dynamic";
}

void run_show(const ShowOptions& o) {
  h5::Reader r(o.input, "clinker.fragment_impact", 1);
  const double slice = units::to_si(o.slice_width, "m");
  if (!(slice > 0)) {
    throw ConfigError(fmt::format("--slice-width = {}: must be > 0", o.slice_width));
  }
  const auto mass = r.read("/fragments/mass", "kg");
  const auto count = r.read_integers("/fragments/element_count");
  const auto fragment = r.read_integers("/elements/fragment");
  const auto final_position = r.read("/elements/position", "m");
  const auto ledger = r.read("/energy/ledger", "J");
  const auto ledger_names = r.read_strings("/energy/ledger_names");
  const auto by_tag = r.read_integers("/broken/by_tag");
  const auto tag_names = r.read_strings("/broken/tag_names");
  const auto by_mode = r.read_integers("/broken/by_mode");
  double total = 0;
  for (double m : mass) total += m;
  if (mass.empty() || total <= 0) throw FileError(o.input + ": no fragments");

  // Summary.
  auto num = [&](const char* name) { return r.number_attribute("/summary", name); };
  std::cout << fmt::format("impact {}\n", o.input);
  std::cout << fmt::format("  {:.4g} J at {:.4g} m/s; {:.4g} us simulated\n", num("energy_J"),
                           num("velocity_m_per_s"), num("duration_s") * 1e6);
  std::cout << fmt::format("  stop: {}\n", r.string_attribute("/summary", "stop_reason"));
  int64_t singles = 0;
  for (int64_t c : count) singles += c == 1;
  std::cout << fmt::format(
      "  fragments {} ({} single elements); largest {:.4f}, second {:.4f}; t10 {:.2f} %\n",
      mass.size(), singles, num("largest_fraction"), num("second_largest_fraction"),
      num("t10_percent"));
  std::cout << fmt::format("  broken beams {:.0f}:", num("broken_beams"));
  for (std::size_t t = 0; t < by_tag.size() && t < tag_names.size(); ++t) {
    std::cout << fmt::format(" {} {}", tag_names[t], by_tag[t]);
  }
  std::cout << fmt::format("; stretching {}, bending {}\n", by_mode.at(0), by_mode.at(1));
  double alpha = 0;
  bool have_fit = true;
  try {
    alpha = num("small_fragment_exponent");
    std::cout << fmt::format(
        "  small fragments (m <= M/40): alpha = {:.3f} [{:.3f}, {:.3f}] ({:.0f} fragments)\n",
        alpha, num("small_fragment_exponent_lower"), num("small_fragment_exponent_upper"),
        num("small_fragment_count"));
  } catch (const Error&) {
    have_fit = false;
    std::cout << fmt::format("  small fragments: no fit ({})\n",
                             r.string_attribute("/summary", "small_fragment_exponent_note"));
  }
  std::cout << "  energy (J):";
  for (std::size_t k = 0; k < ledger.size() && k < ledger_names.size(); ++k) {
    std::cout << fmt::format(" {} {:.4g}", ledger_names[k], ledger[k]);
  }
  std::cout << fmt::format("; error {:.2f} %\n",
                           100 * r.number_attribute("/energy", "relative_error"));

  // Where the plots go.
  std::filesystem::path stem(o.output.empty() ? o.input : o.output);
  stem.replace_extension();
  const std::string ext = o.format;
  const std::filesystem::path mass_dat = stem.string() + "_mass.dat",
                              mass_gp = stem.string() + "_mass.gp",
                              mass_fig = stem.string() + "_mass." + ext,
                              slice_dat = stem.string() + "_slices.dat",
                              slice_gp = stem.string() + "_slices.gp",
                              slice_fig = stem.string() + "_slices." + ext;

  // Mass distribution: fragments counted per element-count octave [2^k, 2^(k+1)), as the
  // density n_k / (N_f * width) per element, against m / M.
  const double m1 = *std::min_element(mass.begin(), mass.end());
  double x1 = 0, y1 = 0;  // the first bin, where the guide line of the fit starts
  {
    std::ofstream dat = open_figure_file(mass_dat);
    dat << "# m/M  P(m) per element mass  fragments in bin  (octaves of element count)\n";
    std::vector<int64_t> octave(64, 0);
    for (int64_t c : count) ++octave[std::size_t(std::floor(std::log2(double(c))))];
    for (std::size_t k = 0; k < octave.size(); ++k) {
      if (octave[k] == 0) continue;
      const double lo = std::ldexp(1.0, int(k)), width = lo;  // counts lo .. 2lo - 1
      const double centre = std::sqrt(lo * (2 * lo - 1));
      const double x = centre * m1 / total, y = double(octave[k]) / (double(mass.size()) * width);
      if (x1 == 0) x1 = x, y1 = y;
      dat << fmt::format("{:.6e} {:.6e} {}\n", x, y, octave[k]);
    }
  }
  {
    std::ofstream gp = open_figure_file(mass_gp);
    gp << "set terminal " << terminal(o.format) << "\nset output " << gnuplot_quote(mass_fig)
       << "\nset logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
       << "set xlabel 'fragment mass m / M'\nset ylabel 'P(m) (per element mass)'\n"
       << "set grid\nset key top right\nset samples 400\n"
       << "set arrow from 0.025, graph 0 to 0.025, graph 1 nohead dt 2\n"
       << "set label 'M/40' at 0.025, graph 0.95 offset 0.5,0\n";
    gp << "plot " << gnuplot_quote(mass_dat) << " using 1:2 with points pt 7 title 'fragments'";
    if (have_fit) {
      // A guide with the fitted slope through the first bin, over the fitted range m <= M/40.
      gp << fmt::format(
          ", (x <= 0.025 ? {:.6e} * (x / {:.6e})**(-{:.4f}) : 1/0) with lines lw 2 title "
          "'alpha = {:.2f} (fit, m <= M/40)'",
          y1, x1, alpha, alpha);
    }
    gp << "\n";
  }

  // Slices like Fig. 4: three planes through the centre (x-z at y = 0, y-z at x = 0, x-y at
  // mid-height), elements within half the slice width, at their positions in the sample
  // (before the impact, so the cracks show where they ran) when the sample file is readable,
  // else at the final positions. Colour: fragment rank (0 = largest); single elements grey.
  std::filesystem::path sample_path =
      std::filesystem::path(o.sample.empty() ? meta_string(r.meta().config, "sample") : o.sample);
  std::vector<double> px, py, pz;
  std::string where = "final positions";
  const std::size_t n = fragment.size();
  if (!sample_path.empty() && std::filesystem::exists(sample_path)) {
    const fracture::Sample s = fracture::read_sample(sample_path);
    if (s.element_count() == n) {
      px = s.x, py = s.y, pz = s.z;
      where = "positions before the impact (" + sample_path.string() + ")";
    }
  }
  if (px.empty()) {
    for (std::size_t e = 0; e < n; ++e) {
      px.push_back(final_position[3 * e]);
      py.push_back(final_position[3 * e + 1]);
      pz.push_back(final_position[3 * e + 2]);
    }
  }
  double cx = 0, cy = 0, cz = 0;
  for (std::size_t e = 0; e < n; ++e) cx += px[e], cy += py[e], cz += pz[e];
  cx /= double(n), cy /= double(n), cz /= double(n);
  {
    std::ofstream dat = open_figure_file(slice_dat);
    const char* names[3] = {"x-z at y = 0", "y-z at x = 0", "x-y at mid-height"};
    for (int plane = 0; plane < 3; ++plane) {
      dat << "# " << names[plane] << ": u(um) v(um) colour fragment\n";
      for (std::size_t e = 0; e < n; ++e) {
        const double off = plane == 0 ? py[e] - cy : plane == 1 ? px[e] - cx : pz[e] - cz;
        if (std::abs(off) > 0.5 * slice) continue;
        const double u = plane == 1 ? py[e] - cy : px[e] - cx;
        const double v = plane == 2 ? py[e] - cy : pz[e] - cz;
        const int64_t f = fragment[e];
        const int colour = count[std::size_t(f)] == 1 ? -1 : int(f % 12);
        dat << fmt::format("{:.4f} {:.4f} {} {}\n", u * 1e6, v * 1e6, colour, f);
      }
      dat << "\n\n";
    }
  }
  {
    std::ofstream gp = open_figure_file(slice_gp);
    gp << "set terminal " << terminal(o.format) << "\nset output " << gnuplot_quote(slice_fig)
       << "\nset multiplot layout 1,3 title 'fragments (colour: rank, grey: single elements), "
       << where << "'\nset size ratio -1\nunset key\nset cbrange [-1:11]\n"
       << "set palette defined (-1 '#bbbbbb', 0 '#d62728', 1 '#1f77b4', 2 '#2ca02c', 3 "
          "'#ff7f0e', 4 '#9467bd', 5 '#8c564b', 6 '#e377c2', 7 '#17becf', 8 '#bcbd22', 9 "
          "'#7f7f7f', 10 '#aec7e8', 11 '#ffbb78')\nunset colorbox\n";
    const char* titles[3] = {"x-z (y = 0)", "y-z (x = 0)", "x-y (mid-height)"};
    const char* axes[3][2] = {{"x [um]", "z [um]"}, {"y [um]", "z [um]"}, {"x [um]", "y [um]"}};
    for (int plane = 0; plane < 3; ++plane) {
      gp << fmt::format("set title '{}'\nset xlabel '{}'\nset ylabel '{}'\n", titles[plane],
                        axes[plane][0], axes[plane][1]);
      gp << "plot " << gnuplot_quote(slice_dat) << " index " << plane
         << " using 1:2:3 with points pt 7 ps 0.6 palette\n";
    }
    gp << "unset multiplot\n";
  }
  std::cout << fmt::format("  data {} {}\n", mass_dat.string(), slice_dat.string());
  if (run_gnuplot(mass_gp)) std::cout << "wrote " << mass_fig.string() << '\n';
  if (run_gnuplot(slice_gp)) std::cout << "wrote " << slice_fig.string() << '\n';
}

}  // namespace

void attach_fragment_show(CLI::App& fragment) {
  auto o = std::make_shared<ShowOptions>();
  CLI::App* show = fragment.add_subcommand(
      "show", "Summary of an impact and plots: fragment mass distribution, Fig. 4-like slices");
  show->add_option("impact", o->input, "Impact file from `clinker fragment impact`")->required();
  show->add_option("-o,--output", o->output,
                   "Stem of the plots (default: the impact file's); writes STEM_mass.svg and "
                   "STEM_slices.svg with their .dat and .gp");
  show->add_option("--format", o->format, "svg (default) or png")
      ->check(CLI::IsMember({"svg", "png"}));
  show->add_option("--slice-width", o->slice_width, "Thickness of the slices (default 5 um)");
  show->add_option("--sample", o->sample,
                   "Sample file for the positions before the impact (default: the one the impact "
                   "names)");
  show->callback([o] { run_show(*o); });
}

}  // namespace clinker::cli
