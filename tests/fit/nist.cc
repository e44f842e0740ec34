#include "nist.h"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace stemcut::testing {
namespace {

int SignificantDigits(const std::string& text) {
  int digits = 0;
  bool started = false;
  for (char c : text) {
    if (c == 'e' || c == 'E') break;
    if (c >= '0' && c <= '9') {
      if (c != '0') started = true;
      if (started) ++digits;
    }
  }
  return digits;
}

}  // namespace

NistProblem ReadNist(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  NistProblem p;
  const auto slash = path.find_last_of('/');
  p.name = path.substr(slash + 1, path.size() - slash - 5);
  const std::regex param(R"(^\s*b(\d+)\s*=\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$)");
  const std::regex rss(R"(^Residual Sum of Squares:\s*(\S+))");
  const std::regex data_header(R"(^Data:\s+y\s)");
  std::string line;
  bool in_data = false;
  p.starts.resize(2);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    if (in_data) {
      std::istringstream row(line);
      std::vector<double> v;
      double value;
      while (row >> value) v.push_back(value);
      if (v.empty()) continue;
      p.y.push_back(v[0]);
      p.x1.push_back(v.at(1));
      if (v.size() > 2) p.x2.push_back(v[2]);
    } else if (std::regex_match(line, m, param)) {
      p.starts[0].push_back(std::stod(m[2]));
      p.starts[1].push_back(std::stod(m[3]));
      p.certified_values.push_back(std::stod(m[4]));
      p.certified_sd.push_back(std::stod(m[5]));
      p.certified_digits.push_back(SignificantDigits(m[4]));
      p.certified_sd_digits.push_back(SignificantDigits(m[5]));
    } else if (std::regex_search(line, m, rss)) {
      p.certified_rss = std::stod(m[1]);
    } else if (std::regex_search(line, data_header)) {
      in_data = true;
    }
  }
  if (p.certified_values.empty() || p.y.empty()) throw std::runtime_error("malformed " + path);
  return p;
}

double LogRelativeError(double x, double c, int digits) {
  const double err = c == 0.0 ? std::abs(x) : std::abs(x - c) / std::abs(c);
  if (err == 0.0) return digits;
  if (!std::isfinite(err)) return 0.0;
  return std::clamp(-std::log10(err), 0.0, static_cast<double>(digits));
}

fit::Problem MakeNistFitProblem(const NistProblem& nist) {
  std::vector<fit::ParameterSpec> specs;
  for (size_t j = 0; j < nist.certified_values.size(); ++j) {
    specs.push_back({"b" + std::to_string(j + 1), false});
  }
  fit::Observations obs;
  obs.y = nist.y;
  const std::vector<double> x = nist.x1;
  const std::vector<double> x2 = nist.x2;
  const std::string& n = nist.name;
  // One fixed-size instantiation per model: the parameter count is written at each call.
  auto make = [&]<int P>(auto curve) { return fit::MakeCurveProblemFixed<P>(curve, specs, obs); };
  constexpr double kPi = 3.141592653589793238462643383279;

  if (n == "Misra1a" || n == "BoxBOD") {
    return make.template operator()<2>([x](const auto* b, int i) {
      using std::exp;
      return b[0] * (1.0 - exp(-b[1] * x[i]));
    });
  }
  if (n == "Misra1b") {
    return make.template operator()<2>([x](const auto* b, int i) {
      using std::pow;
      return b[0] * (1.0 - pow(1.0 + b[1] * x[i] / 2.0, -2.0));
    });
  }
  if (n == "Misra1c") {
    return make.template operator()<2>([x](const auto* b, int i) {
      using std::pow;
      return b[0] * (1.0 - pow(1.0 + 2.0 * b[1] * x[i], -0.5));
    });
  }
  if (n == "Misra1d") {
    return make.template operator()<2>(
        [x](const auto* b, int i) { return b[0] * b[1] * x[i] / (1.0 + b[1] * x[i]); });
  }
  if (n == "Chwirut1" || n == "Chwirut2") {
    return make.template operator()<3>([x](const auto* b, int i) {
      using std::exp;
      return exp(-b[0] * x[i]) / (b[1] + b[2] * x[i]);
    });
  }
  if (n == "DanWood") {
    return make.template operator()<2>([x](const auto* b, int i) {
      using std::pow;
      return b[0] * pow(x[i], b[1]);
    });
  }
  if (n == "Bennett5") {
    return make.template operator()<3>([x](const auto* b, int i) {
      using std::pow;
      return b[0] * pow(b[1] + x[i], -1.0 / b[2]);
    });
  }
  if (n == "ENSO") {
    return make.template operator()<9>([x, kPi](const auto* b, int i) {
      using std::cos;
      using std::sin;
      const double t = 2.0 * kPi * x[i];
      return b[0] + b[1] * cos(t / 12.0) + b[2] * sin(t / 12.0) + b[4] * cos(t / b[3]) +
             b[5] * sin(t / b[3]) + b[7] * cos(t / b[6]) + b[8] * sin(t / b[6]);
    });
  }
  if (n == "Eckerle4") {
    return make.template operator()<3>([x](const auto* b, int i) {
      using std::exp;
      const auto u = (x[i] - b[2]) / b[1];
      return (b[0] / b[1]) * exp(-0.5 * u * u);
    });
  }
  if (n == "Gauss1" || n == "Gauss2" || n == "Gauss3") {
    return make.template operator()<8>([x](const auto* b, int i) {
      using std::exp;
      const auto u = x[i] - b[3];
      const auto v = x[i] - b[6];
      return b[0] * exp(-b[1] * x[i]) + b[2] * exp(-u * u / (b[4] * b[4])) +
             b[5] * exp(-v * v / (b[7] * b[7]));
    });
  }
  if (n == "Hahn1" || n == "Thurber") {
    return make.template operator()<7>([x](const auto* b, int i) {
      const double t = x[i];
      return (b[0] + b[1] * t + b[2] * t * t + b[3] * t * t * t) /
             (1.0 + b[4] * t + b[5] * t * t + b[6] * t * t * t);
    });
  }
  if (n == "Kirby2") {
    return make.template operator()<5>([x](const auto* b, int i) {
      const double t = x[i];
      return (b[0] + b[1] * t + b[2] * t * t) / (1.0 + b[3] * t + b[4] * t * t);
    });
  }
  if (n == "Lanczos1" || n == "Lanczos2" || n == "Lanczos3") {
    return make.template operator()<6>([x](const auto* b, int i) {
      using std::exp;
      return b[0] * exp(-b[1] * x[i]) + b[2] * exp(-b[3] * x[i]) + b[4] * exp(-b[5] * x[i]);
    });
  }
  if (n == "MGH09") {
    return make.template operator()<4>([x](const auto* b, int i) {
      const double t = x[i];
      return b[0] * (t * t + t * b[1]) / (t * t + t * b[2] + b[3]);
    });
  }
  if (n == "MGH10") {
    return make.template operator()<3>([x](const auto* b, int i) {
      using std::exp;
      return b[0] * exp(b[1] / (x[i] + b[2]));
    });
  }
  if (n == "MGH17") {
    return make.template operator()<5>([x](const auto* b, int i) {
      using std::exp;
      return b[0] + b[1] * exp(-x[i] * b[3]) + b[2] * exp(-x[i] * b[4]);
    });
  }
  if (n == "Nelson") {
    // log[y] = b1 − b2·x1·exp(−b3·x2): the response is log y.
    for (double& v : obs.y) v = std::log(v);
    return make.template operator()<3>([x, x2](const auto* b, int i) {
      using std::exp;
      return b[0] - b[1] * x[i] * exp(-b[2] * x2[i]);
    });
  }
  if (n == "Rat42") {
    return make.template operator()<3>([x](const auto* b, int i) {
      using std::exp;
      return b[0] / (1.0 + exp(b[1] - b[2] * x[i]));
    });
  }
  if (n == "Rat43") {
    return make.template operator()<4>([x](const auto* b, int i) {
      using std::exp;
      using std::pow;
      return b[0] / pow(1.0 + exp(b[1] - b[2] * x[i]), 1.0 / b[3]);
    });
  }
  if (n == "Roszman1") {
    // NIST's arctan[b3/(x-b4)] is the angle of the point (x - b4, b3), i.e.
    // atan2: with x - b4 < 0 throughout, plain atan would shift b1 by exactly 1.
    return make.template operator()<4>([x, kPi](const auto* b, int i) {
      using std::atan2;
      return b[0] - b[1] * x[i] - atan2(b[2], x[i] - b[3]) / kPi;
    });
  }
  throw std::runtime_error("no model for NIST problem " + n);
}

}  // namespace stemcut::testing
