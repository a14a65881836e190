// `sparring-lab plot`: learning curves as a PNG through gnuplot. With --group, the
// runs of one configuration (a grid's CONFIG/seed-K directories) become one curve: the
// median over seeds with a band from the worst to the best seed, so that algorithms
// compare at a glance rather than as a tangle of single runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "cli/shared_options.h"
#include "lab/csv.h"
#include "lab/tools.h"

namespace sparring::lab {

namespace fs = std::filesystem;

namespace {

struct Curve {
  std::string label;
  std::vector<fs::path> runs;
};

std::string quoteFree(std::string s) {
  std::replace(s.begin(), s.end(), '\'', ' ');
  return s;
}

// "hopper/ppo_iteration-steps-2000" for .../hopper/ppo_iteration-steps-2000/seed-3.
std::string configurationLabel(const fs::path& run) {
  const fs::path config = fs::absolute(run).lexically_normal().parent_path();
  const std::string env = config.parent_path().filename().string();
  return (env.empty() ? "" : env + "/") + config.filename().string();
}

std::vector<Curve> curves(const std::vector<std::string>& runs, bool group) {
  std::vector<Curve> out;
  std::map<std::string, size_t> index;
  for (const auto& r : runs) {
    const fs::path run(fs::path(r).lexically_normal());
    if (!group) {
      out.push_back({r, {run}});
      continue;
    }
    const std::string label = configurationLabel(run);
    auto [at, inserted] = index.emplace(label, out.size());
    if (inserted) out.push_back({label, {}});
    out[at->second].runs.push_back(run);
  }
  return out;
}

// Rows "steps median min max" over the runs of a curve, up to the shortest run; a
// row where no run has a value (evaluations are not every iteration) is left out.
void writeCurve(const Curve& c, const std::string& column, const fs::path& file) {
  std::vector<std::vector<double>> ys;
  std::vector<double> steps;
  size_t rows = SIZE_MAX;
  for (size_t i = 0; i < c.runs.size(); ++i) {
    std::vector<double> s;
    ys.push_back(csvColumn(c.runs[i] / "progress.csv", column, &s));
    if (i == 0) steps = s;
    rows = std::min(rows, ys.back().size());
  }
  std::ofstream d(file);
  std::vector<double> at;
  for (size_t k = 0; k < rows; ++k) {
    at.clear();
    for (const auto& y : ys)
      if (std::isfinite(y[k])) at.push_back(y[k]);
    if (at.empty()) continue;
    std::sort(at.begin(), at.end());
    const size_t n = at.size();
    const double median = n % 2 ? at[n / 2] : 0.5 * (at[n / 2 - 1] + at[n / 2]);
    d << steps[k] << " " << median << " " << at.front() << " " << at.back() << "\n";
  }
}

}  // namespace

void requireGnuplot(const std::string& command) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw std::runtime_error(command + " needs gnuplot (Debian: apt-get install gnuplot-nox)");
}

void runGnuplot(const std::string& script) {
  const fs::path file = fs::temp_directory_path() / ("sparring-gnuplot-" + std::to_string(std::random_device{}()) + ".gp");
  std::ofstream(file) << script;
  const std::string command = "gnuplot '" + file.string() + "' 2>&1";
  const int rc = std::system(command.c_str());
  fs::remove(file);
  if (rc != 0) throw std::runtime_error("gnuplot failed (exit " + std::to_string(rc) + ")");
}

std::string gnuplotQuoted(std::string s) { return "'" + quoteFree(std::move(s)) + "'"; }

void addPlotCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("plot", "Learning curves of runs as a PNG, through gnuplot");
  static std::vector<std::string> runs;
  static std::string out = "curves.png", column = "mean_return", title;
  static bool group = false;
  cmd->add_option("runs", runs, "Run directories (each with progress.csv)")->required();
  cli::addOut(*cmd, out, "PNG file", false);
  cmd->add_option("--y", column, "Column: mean_return, eval_return, eval_reward_per_step, policy_std, value_loss, steps_per_s")->capture_default_str();
  cmd->add_option("--title", title, "Title");
  cmd->add_flag("--group", group, "One curve per configuration (runs in the same directory, as a grid writes them): median over seeds, band from min to max");
  cmd->callback([] {
    requireGnuplot("plot");
    const auto list = curves(runs, group);
    const fs::path tmp = fs::temp_directory_path() / ("sparring-plot-" + std::to_string(std::random_device{}()));
    fs::create_directories(tmp);
    std::ostringstream script;
    script << "set terminal pngcairo size 1000,600 noenhanced\nset output '" << quoteFree(out) << "'\nset key below\nset grid\n"
           << "set xlabel 'environment steps'\nset ylabel '" << quoteFree(column) << "'\n";
    if (!title.empty()) script << "set title '" << quoteFree(title) << "'\n";
    script << "plot ";
    try {
      for (size_t i = 0; i < list.size(); ++i) {
        const fs::path data = tmp / ("curve" + std::to_string(i) + ".dat");
        writeCurve(list[i], column, data);
        const std::string file = "'" + data.string() + "'", color = " lc " + std::to_string(i + 1);
        const std::string label = quoteFree(list[i].label) + (group ? " (" + std::to_string(list[i].runs.size()) + " runs)" : "");
        script << (i ? ", " : "");
        if (group) script << file << " using 1:3:4 with filledcurves fs transparent solid 0.2 noborder" << color << " notitle, ";
        script << file << " using 1:2 with lines lw 2" << color << " title '" << label << "'";
      }
    } catch (...) {
      fs::remove_all(tmp);
      throw;
    }
    script << "\n";
    try {
      runGnuplot(script.str());
    } catch (...) {
      fs::remove_all(tmp);
      throw;
    }
    fs::remove_all(tmp);
    std::printf("wrote %s (%zu curves from %zu runs)\n", out.c_str(), list.size(), runs.size());
  });
}

}  // namespace sparring::lab
