#include "memsnav/io/plot.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace memsnav::io {

namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void write_panel(std::ostream& gp, const std::filesystem::path& dir, const PlotSpec& spec, int panel) {
  gp << "reset\nset grid\nset key " << spec.key << " opaque box\n";
  // The "\\n" line break must stay unescaped (quote() would turn it into a literal backslash).
  std::string title = quote(spec.title);
  if (!spec.subtitle.empty()) {
    const std::string sub = quote(spec.subtitle);
    title.pop_back();
    title += "\\n{/*0.8 " + sub.substr(1, sub.size() - 2) + "}\"";
  }
  gp << "set title " << title << " enhanced\n";
  gp << "set xlabel " << quote(spec.xlabel) << " noenhanced\nset ylabel " << quote(spec.ylabel) << " noenhanced\n";
  if (spec.logx) gp << "set logscale x\nset format x '10^{%L}'\n";
  if (spec.logy) gp << "set logscale y\nset format y '10^{%L}'\n";
  if (spec.equal_axes) gp << "set size ratio -1\n";
  gp << "plot ";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    const auto data = dir / ("p" + std::to_string(panel) + "_s" + std::to_string(i) + ".dat");
    std::ofstream d(data);
    d << std::setprecision(10);
    const bool bars = s.style == "yerrorbars" && s.ylo.size() == s.x.size() && s.yhi.size() == s.x.size();
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      d << s.x[k] << ' ' << s.y[k];
      if (bars) d << ' ' << s.ylo[k] << ' ' << s.yhi[k];
      d << '\n';
    }
    if (i) gp << ", ";
    gp << quote(data.string()) << (bars ? " using 1:2:3:4" : " using 1:2") << " with " << s.style << ' ' << s.extra
       << " title " << quote(s.title) << " noenhanced";
  }
  gp << "\n";
}

std::string terminal_for(const std::filesystem::path& out, int w, int h) {
  const auto ext = out.extension().string();
  std::ostringstream t;
  if (ext == ".svg") {
    t << "set terminal svg size " << w << "," << h << " dynamic enhanced font 'Sans,12' background '#ffffff'";
  } else if (ext == ".png") {
    t << "set terminal pngcairo size " << w << "," << h << " enhanced font 'Sans,11'";
  } else {
    throw std::runtime_error("figure " + out.string() + ": extension must be .png or .svg");
  }
  return t.str();
}

void run(const std::filesystem::path& out, const std::vector<PlotSpec>& panels, int rows, int cols, int w, int h) {
  if (!gnuplot_available()) throw std::runtime_error("gnuplot not found (apt-get install gnuplot-nox) for " + out.string());
  char tmpl[] = "/tmp/memsnav-plot-XXXXXX";
  if (!::mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary folder for " + out.string());
  const std::filesystem::path dir(tmpl);
  auto tmp_out = out;
  tmp_out += ".tmp." + std::to_string(::getpid()) + out.extension().string();
  {
    std::ofstream gp(dir / "plot.gp");
    gp << terminal_for(out, w, h) << "\nset output " << quote(tmp_out.string()) << "\n";
    if (panels.size() > 1) gp << "set multiplot layout " << rows << "," << cols << "\n";
    for (std::size_t p = 0; p < panels.size(); ++p) write_panel(gp, dir, panels[p], static_cast<int>(p));
    if (panels.size() > 1) gp << "unset multiplot\n";
    gp << "set output\n";
  }
  const std::string cmd = "gnuplot " + quote((dir / "plot.gp").string()) + " 2>" + quote((dir / "err.txt").string());
  const int rc = std::system(cmd.c_str());
  std::string err;
  {
    std::ifstream e(dir / "err.txt");
    std::ostringstream ss;
    ss << e.rdbuf();
    err = ss.str();
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (rc != 0) {
    std::filesystem::remove(tmp_out, ec);
    throw std::runtime_error("gnuplot failed for " + out.string() + ": " + err);
  }
  std::filesystem::rename(tmp_out, out);
}

}  // namespace

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void write_plot(const std::filesystem::path& out, const PlotSpec& spec, int width_px, int height_px) {
  run(out, {spec}, 1, 1, width_px, height_px);
}

void write_plot_grid(const std::filesystem::path& out, const std::vector<PlotSpec>& panels, int rows, int cols,
                     int width_px, int height_px) {
  run(out, panels, rows, cols, width_px, height_px);
}

}  // namespace memsnav::io
