#include "apps/plots.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/temporary_directory.h"

namespace contactplan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A number for a data file; gnuplot skips "NaN" points (JSON null: a non-finite value).
std::string Number(const json& value) {
  return value.is_number() ? json(value.get<double>()).dump() : "NaN";
}

// gnuplot string literal: single quotes, a quote doubled.
std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

void WriteCostData(const json& result, const fs::path& path) {
  std::ofstream out(path);
  out << "# iteration cost trust_radius\n";
  const json& iterations = result.at("iterations");
  for (size_t i = 0; i < iterations.size(); ++i) {
    out << i << " " << Number(iterations[i].at("cost")) << " "
        << Number(iterations[i].at("trust_radius")) << "\n";
  }
}

void WriteErrorData(const json& errors, const fs::path& path) {
  std::ofstream out(path);
  out << "# t position_m orientation_deg\n";
  const json& t = errors.at("t");
  for (size_t k = 0; k < t.size(); ++k) {
    out << Number(t[k]) << " " << Number(errors.at("position_m")[k]) << " "
        << Number(errors.at("orientation_deg")[k]) << "\n";
  }
}

// World x, y of body row `row` in each frame of `frames`.
void WritePathData(const json& frames, size_t row, const fs::path& path) {
  std::ofstream out(path);
  out << "# x y\n";
  for (const json& frame : frames) {
    const json& pose = frame.at("poses").at(row);
    out << Number(pose[0]) << " " << Number(pose[1]) << "\n";
  }
}

// Whether `key` is a number > 0 in each of `iterations` and there is at least one (a log axis
// needs a value to scale).
bool AllPositive(const json& iterations, const std::string& key) {
  if (iterations.empty()) return false;
  for (const json& it : iterations) {
    if (!it.at(key).is_number() || !(it.at(key).get<double>() > 0.0)) return false;
  }
  return true;
}

// Runs `gnuplot script` in `dir`; throws with gnuplot's stderr when it fails or is missing.
void RunGnuplot(const fs::path& dir, const fs::path& script) {
  const fs::path log = dir / "gnuplot.log";
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start gnuplot: fork failed");
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    if (chdir(dir.c_str()) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    _exit(errno == ENOENT ? 127 : 126);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    throw std::runtime_error(
        "gnuplot not found on PATH: the plots need Debian's gnuplot-nox (scripts/setup installs "
        "it; --no-plots skips them)");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream in(log);
    const std::string message((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    throw std::runtime_error("gnuplot failed: " + message);
  }
}

}  // namespace

std::vector<std::string> WritePlots(const json& result, const std::string& dir) {
  const io::TemporaryDirectory work("contactplan_plots_");
  const fs::path& tmp = work.path();
  const json& iterations = result.at("iterations");
  const json& object = result.at("object");
  const json& frames = result.at("frames");
  const std::string body = object.at("body").get<std::string>();
  const std::string title =
      result.at("task").get<std::string>() + " (" + result.at("planner").get<std::string>() + ")";

  std::string script =
      "set terminal svg size 720,420 dynamic noenhanced font 'sans,12' background '#ffffff'\n"
      "set grid lc '#dddddd'\nset key top right\n";
  std::vector<std::string> plots = {"cost.svg", "error.svg"};

  WriteCostData(result, tmp / "cost.dat");
  script += "set output 'cost.svg'\nset title " +
            Quoted(title + ": cost and trust radius per iteration") +
            "\nset xlabel 'trust-region iteration'\nset ylabel 'cost'\n"
            "set y2label 'trust radius'\nset ytics nomirror\nset y2tics\n";
  if (AllPositive(iterations, "cost")) script += "set logscale y\n";
  if (AllPositive(iterations, "trust_radius")) script += "set logscale y2\n";
  // Without iterations, gnuplot rejects a plot with no defined point ("all points y value
  // undefined"): a constant outside fixed ranges draws empty axes under the label instead.
  script += iterations.empty()
                ? "set label 'no trust-region iterations' at graph 0.5, 0.5 center\n"
                  "set y2range [0:1]\nplot [0:1] [0:1] 2 notitle\nunset label\nset autoscale y2\n"
                : "plot 'cost.dat' using 1:2 with linespoints lw 2 lc '#1f77b4' title 'cost', \\\n"
                  "     '' using 1:3 axes x1y2 with lines dt 2 lw 2 lc '#d62728' "
                  "title 'trust radius'\n";
  script += "unset logscale\nunset y2tics\nunset y2label\nset ytics mirror\n";

  WriteErrorData(object.at("errors").at("predicted"), tmp / "error_predicted.dat");
  WriteErrorData(object.at("errors").at("executed"), tmp / "error_executed.dat");
  script += "set output 'error.svg'\nset multiplot layout 2,1 title " +
            Quoted(title + ": " + body + " error, predicted vs MuJoCo") +
            "\nunset title\nset xlabel ''\nset ylabel 'position error [m]'\n"
            "plot 'error_predicted.dat' using 1:2 with linespoints lw 2 lc '#1f77b4' "
            "title 'predicted', \\\n"
            "     'error_executed.dat' using 1:2 with linespoints dt 2 lw 2 lc '#d62728' "
            "title 'MuJoCo'\n"
            "set xlabel 't [s]'\nset ylabel 'orientation error [deg]'\n"
            "plot 'error_predicted.dat' using 1:3 with linespoints lw 2 lc '#1f77b4' "
            "title 'predicted', \\\n"
            "     'error_executed.dat' using 1:3 with linespoints dt 2 lw 2 lc '#d62728' "
            "title 'MuJoCo'\n"
            "unset multiplot\n";

  if (object.at("kind") == "planar") {
    plots.push_back("plan.svg");
    const json& bodies = frames.at("bodies");
    const json& robot = frames.at("robot_bodies");
    std::string plot = "plot ";
    const std::string colors[] = {"#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2"};
    int robot_index = 0;
    for (size_t row = 0; row < bodies.size(); ++row) {
      const std::string name = bodies[row].get<std::string>();
      if (name == body) {
        WritePathData(frames.at("predicted"), row, tmp / "object_predicted.dat");
        WritePathData(frames.at("executed"), row, tmp / "object_executed.dat");
        plot += "'object_predicted.dat' with linespoints lw 2 pt 7 ps 0.4 lc '#1f77b4' title " +
                Quoted(name + ", predicted") + ", \\\n     ";
        plot += "'object_executed.dat' with linespoints dt 2 lw 2 pt 7 ps 0.4 lc '#d62728' title " +
                Quoted(name + ", MuJoCo") + ", \\\n     ";
      } else if (std::find(robot.begin(), robot.end(), bodies[row]) != robot.end()) {
        const std::string data = "robot_" + std::to_string(row) + ".dat";
        WritePathData(frames.at("predicted"), row, tmp / data);
        plot += Quoted(data) + " with linespoints lw 1.5 pt 7 ps 0.3 lc '" +
                colors[robot_index++ % 5] + "' title " + Quoted(name) + ", \\\n     ";
      }
    }
    plot += "'+' using (" + Number(object.at("target")[0]) + "):(" +
            Number(object.at("target")[1]) +
            ") every ::0::0 with points pt 6 ps 2 lw 2 lc 'black' title 'goal'\n";
    script +=
        "set output 'plan.svg'\nset title " + Quoted(title + ": top view (world x-y)") +
        "\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nset key outside right\n" +
        plot + "set size noratio\n";
  }

  script += "unset output\n";
  const fs::path script_path = tmp / "plots.gp";
  std::ofstream(script_path) << script;
  RunGnuplot(tmp, script_path);
  std::vector<std::string> written;
  for (const std::string& name : plots) {
    const std::string path = (fs::path(dir) / name).string();
    io::WriteFileAtomically(path, io::ReadFile((tmp / name).string()));
    written.push_back(path);
  }
  return written;
}

}  // namespace contactplan::cli
