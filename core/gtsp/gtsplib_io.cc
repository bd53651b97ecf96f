#include "core/gtsp/gtsplib_io.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <ostream>
#include <set>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/common/status_macros.h"

namespace taskseq::gtsp {

namespace {

enum class WeightType { kNone, kEuc2d, kCeil2d, kAtt, kGeo, kExplicit };

// TSPLIB's nint: round half up.
double Nint(double x) { return std::floor(x + 0.5); }

// TSPLIB's geographical latitude or longitude [rad] of a DDD.MM coordinate.
double GeoRadians(double x) {
  constexpr double kPi = 3.141592;  // TSPLIB's own constant, part of the metric.
  const double deg = std::trunc(x);
  const double min = x - deg;
  return kPi * (deg + 5.0 * min / 3.0) / 180.0;
}

double Distance(WeightType type, double xi, double yi, double xj, double yj) {
  const double dx = xi - xj;
  const double dy = yi - yj;
  switch (type) {
    case WeightType::kEuc2d:
      return Nint(std::sqrt(dx * dx + dy * dy));
    case WeightType::kCeil2d:
      return std::ceil(std::sqrt(dx * dx + dy * dy));
    case WeightType::kAtt: {
      const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
      const double t = Nint(r);
      return t < r ? t + 1.0 : t;
    }
    case WeightType::kGeo: {
      constexpr double kEarthRadius = 6378.388;
      const double lat_i = GeoRadians(xi);
      const double lon_i = GeoRadians(yi);
      const double lat_j = GeoRadians(xj);
      const double lon_j = GeoRadians(yj);
      const double q1 = std::cos(lon_i - lon_j);
      const double q2 = std::cos(lat_i - lat_j);
      const double q3 = std::cos(lat_i + lat_j);
      return std::trunc(kEarthRadius * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
    }
    default:
      return 0.0;
  }
}

// Splits the input into whitespace-separated tokens that remember their line.
class Lexer {
 public:
  Lexer(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {}

  // Next raw line (for headers); false at end of input.
  bool NextLine(std::string& line) {
    tokens_.clear();
    next_ = 0;
    if (!std::getline(in_, line)) return false;
    ++line_;
    return true;
  }

  // Next token, reading further lines as needed; false at end of input.
  bool NextToken(std::string& token) {
    while (next_ >= tokens_.size()) {
      std::string line;
      if (!std::getline(in_, line)) return false;
      ++line_;
      tokens_ = absl::StrSplit(line, absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
      next_ = 0;
    }
    token = tokens_[next_++];
    return true;
  }

  absl::Status Error(const std::string& reason) const {
    return absl::InvalidArgumentError(absl::StrCat(source_, ":", line_, ": ", reason));
  }

  absl::StatusOr<double> NextNumber(const char* what) {
    std::string token;
    if (!NextToken(token)) return Error(absl::StrCat("unexpected end of file, expected ", what));
    if (token == "inf" || token == "INF") return std::numeric_limits<double>::infinity();
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
      return Error(absl::StrCat("expected ", what, ", got '", token, "'"));
    }
    return value;
  }

  absl::StatusOr<long> NextInteger(const char* what) {
    std::string token;
    if (!NextToken(token)) return Error(absl::StrCat("unexpected end of file, expected ", what));
    long value = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size()) {
      return Error(absl::StrCat("expected ", what, ", got '", token, "'"));
    }
    return value;
  }

  // Ends token mode so the next NextLine starts on a fresh line.
  void EndTokens() {
    tokens_.clear();
    next_ = 0;
  }

 private:
  std::istream& in_;
  std::string source_;
  int line_ = 0;
  std::vector<std::string> tokens_;
  size_t next_ = 0;
};

// Splits "KEY : value", "KEY: value" or "KEY value" into key and value.
void SplitHeader(const std::string& line, std::string& key, std::string& value) {
  std::string s(absl::StripAsciiWhitespace(line));
  size_t end = 0;
  while (end < s.size() && (std::isalnum(static_cast<unsigned char>(s[end])) || s[end] == '_')) {
    ++end;
  }
  key = absl::AsciiStrToUpper(s.substr(0, end));
  std::string rest(absl::StripAsciiWhitespace(s.substr(end)));
  if (!rest.empty() && rest[0] == ':')
    rest = std::string(absl::StripAsciiWhitespace(rest.substr(1)));
  value = rest;
}

// The next non-blank line, split into key and value; false at end of input.
bool NextHeader(Lexer& lex, std::string& key, std::string& value) {
  std::string line;
  while (lex.NextLine(line)) {
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    SplitHeader(line, key, value);
    return true;
  }
  return false;
}

// A tour file names vertices up to this id.
constexpr long kMaxDimension = 200000;
// A problem's costs are a dense matrix: 10,000 vertices hold 763 MiB of it. The largest
// GTSP-LIB instance (217vm1084) has 1,084.
constexpr long kMaxProblemDimension = 10000;

}  // namespace

absl::StatusOr<GtsplibProblem> ReadGtsplib(std::istream& in, const std::string& source) {
  Lexer lex(in, source);
  std::string name;
  std::string comment;
  long dimension = -1;
  long num_sets = -1;
  WeightType weight_type = WeightType::kNone;
  std::string weight_format = "FULL_MATRIX";
  std::vector<double> xs;
  std::vector<double> ys;
  CostMatrix explicit_weights;
  std::vector<std::vector<int>> clusters;
  bool have_coords = false;
  bool have_weights = false;
  bool have_sets = false;
  // Each keyword but COMMENT comes once: a second DIMENSION after NODE_COORD_SECTION would
  // leave the coordinates sized for the first (a fuzzed file read past them).
  std::set<std::string> keys_seen;

  std::string key;
  std::string value;
  while (NextHeader(lex, key, value)) {
    if (key == "EOF") break;
    if (key != "COMMENT" && !keys_seen.insert(key).second) {
      return lex.Error(absl::StrCat(key, " is given twice"));
    }
    if (key == "NAME") {
      name = value;
    } else if (key == "COMMENT") {
      comment = comment.empty() ? value : absl::StrCat(comment, " ", value);
    } else if (key == "TYPE") {
      // GTSP or AGTSP, sometimes with a note after it.
      if (value.rfind("GTSP", 0) != 0 && value.rfind("AGTSP", 0) != 0) {
        return lex.Error(absl::StrCat("TYPE '", value, "' is not GTSP or AGTSP"));
      }
    } else if (key == "DIMENSION") {
      if (!absl::SimpleAtoi(value, &dimension) || dimension <= 0 ||
          dimension > kMaxProblemDimension) {
        return lex.Error(absl::StrCat("DIMENSION '", value, "' must be an integer in 1..",
                                      kMaxProblemDimension, " (the costs are a dense matrix)"));
      }
    } else if (key == "GTSP_SETS") {
      // Every set holds a vertex, so there are at most as many sets as vertices.
      if (!absl::SimpleAtoi(value, &num_sets) || num_sets <= 0 || num_sets > kMaxProblemDimension) {
        return lex.Error(absl::StrCat("GTSP_SETS '", value, "' must be an integer in 1..",
                                      kMaxProblemDimension));
      }
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value == "EUC_2D") {
        weight_type = WeightType::kEuc2d;
      } else if (value == "CEIL_2D") {
        weight_type = WeightType::kCeil2d;
      } else if (value == "ATT") {
        weight_type = WeightType::kAtt;
      } else if (value == "GEO") {
        weight_type = WeightType::kGeo;
      } else if (value == "EXPLICIT") {
        weight_type = WeightType::kExplicit;
      } else {
        return lex.Error(absl::StrCat("EDGE_WEIGHT_TYPE '", value, "' is not supported"));
      }
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      if (value != "FULL_MATRIX" && value != "UPPER_ROW" && value != "LOWER_ROW" &&
          value != "UPPER_DIAG_ROW" && value != "LOWER_DIAG_ROW") {
        return lex.Error(absl::StrCat("EDGE_WEIGHT_FORMAT '", value, "' is not supported"));
      }
      weight_format = value;
    } else if (key == "DISPLAY_DATA_TYPE" || key == "NODE_COORD_TYPE") {
      continue;
    } else if (key == "NODE_COORD_SECTION") {
      if (dimension <= 0) return lex.Error("NODE_COORD_SECTION before DIMENSION");
      xs.assign(dimension, 0.0);
      ys.assign(dimension, 0.0);
      std::vector<bool> seen(dimension, false);
      for (long i = 0; i < dimension; ++i) {
        TASKSEQ_ASSIGN_OR_RETURN(const long id, lex.NextInteger("a node id"));
        if (id < 1 || id > dimension || seen[id - 1]) {
          return lex.Error(absl::StrCat("node id ", id, " is out of range or repeated"));
        }
        seen[id - 1] = true;
        TASKSEQ_ASSIGN_OR_RETURN(xs[id - 1], lex.NextNumber("an x coordinate"));
        TASKSEQ_ASSIGN_OR_RETURN(ys[id - 1], lex.NextNumber("a y coordinate"));
      }
      lex.EndTokens();
      have_coords = true;
    } else if (key == "EDGE_WEIGHT_SECTION") {
      if (dimension <= 0) return lex.Error("EDGE_WEIGHT_SECTION before DIMENSION");
      const size_t n = dimension;
      // The entries in file order, then placed: the matrix is allocated only once the file
      // has held all of them, so a truncated section costs what it holds.
      const bool full = weight_format == "FULL_MATRIX";
      const bool upper = weight_format.rfind("UPPER", 0) == 0;
      const bool diag = weight_format.find("DIAG") != std::string::npos;
      const auto row_begin = [&](size_t i) -> size_t {
        return full ? 0 : upper ? (diag ? i : i + 1) : 0;
      };
      const auto row_end = [&](size_t i) -> size_t {
        return full ? n : upper ? n : (diag ? i + 1 : i);
      };
      std::vector<double> entries;
      for (size_t i = 0; i < n; ++i) {
        for (size_t j = row_begin(i); j < row_end(i); ++j) {
          TASKSEQ_ASSIGN_OR_RETURN(const double w, lex.NextNumber("an edge weight"));
          if (w < 0.0) return lex.Error("edge weights must be >= 0");
          entries.push_back(w);
        }
      }
      lex.EndTokens();
      explicit_weights.assign(n * n, 0.0);
      size_t next = 0;
      for (size_t i = 0; i < n; ++i) {
        for (size_t j = row_begin(i); j < row_end(i); ++j) {
          explicit_weights[i * n + j] = entries[next];
          if (!full) explicit_weights[j * n + i] = entries[next];
          ++next;
        }
      }
      have_weights = true;
    } else if (key == "GTSP_SET_SECTION") {
      if (dimension <= 0 || num_sets <= 0) {
        return lex.Error("GTSP_SET_SECTION before DIMENSION and GTSP_SETS");
      }
      clusters.assign(num_sets, {});
      std::vector<bool> seen(num_sets, false);
      for (long s = 0; s < num_sets; ++s) {
        TASKSEQ_ASSIGN_OR_RETURN(const long id, lex.NextInteger("a set id"));
        if (id < 1 || id > num_sets || seen[id - 1]) {
          return lex.Error(
              absl::StrCat("set id ", id, " is out of range 1..", num_sets, " or repeated"));
        }
        seen[id - 1] = true;
        while (true) {
          TASKSEQ_ASSIGN_OR_RETURN(const long v, lex.NextInteger("a vertex id or -1"));
          if (v == -1) break;
          if (v < 1 || v > dimension) {
            return lex.Error(
                absl::StrCat("set ", id, " names vertex ", v, ", which is not in 1..", dimension));
          }
          clusters[id - 1].push_back(static_cast<int>(v - 1));
        }
      }
      lex.EndTokens();
      have_sets = true;
    } else if (key == "DISPLAY_DATA_SECTION") {
      for (long i = 0; i < dimension * 3; ++i) {
        TASKSEQ_ASSIGN_OR_RETURN(const double ignored, lex.NextNumber("display data"));
        (void)ignored;
      }
      lex.EndTokens();
    } else {
      return lex.Error(absl::StrCat("unknown keyword '", key, "'"));
    }
  }

  if (dimension <= 0) return lex.Error("no DIMENSION");
  if (!have_sets) return lex.Error("no GTSP_SET_SECTION");
  const size_t n = dimension;
  CostMatrix costs;
  if (weight_type == WeightType::kExplicit) {
    if (!have_weights) return lex.Error("EDGE_WEIGHT_TYPE EXPLICIT without EDGE_WEIGHT_SECTION");
    costs = std::move(explicit_weights);
  } else {
    if (weight_type == WeightType::kNone) return lex.Error("no EDGE_WEIGHT_TYPE");
    if (!have_coords) return lex.Error("no NODE_COORD_SECTION");
    costs.assign(n * n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        costs[i * n + j] = i == j ? 0.0 : Distance(weight_type, xs[i], ys[i], xs[j], ys[j]);
      }
    }
  }
  auto instance = GtspInstance::FromMatrix(std::move(clusters), std::move(costs));
  if (!instance.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(source, ": ", instance.status().message()));
  }
  return GtsplibProblem{name, comment, *std::move(instance)};
}

absl::StatusOr<GtsplibProblem> ReadGtsplibFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the file"));
  return ReadGtsplib(in, path);
}

namespace {

void WriteNumber(std::ostream& out, double value) {
  if (!std::isfinite(value)) {
    out << "inf";
  } else if (value == std::floor(value) && std::abs(value) < 9e15) {
    out << static_cast<long long>(value);
  } else {
    char buffer[32];
    const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.write(buffer, ptr - buffer);
  }
}

}  // namespace

void WriteGtsplib(const GtspInstance& instance, const std::string& name, std::ostream& out) {
  const int n = instance.num_vertices();
  out << "NAME : " << name << "\n"
      << "TYPE : " << (instance.symmetric() ? "GTSP" : "AGTSP") << "\n"
      << "COMMENT : written by taskseq\n"
      << "DIMENSION : " << n << "\n"
      << "GTSP_SETS : " << instance.num_clusters() << "\n"
      << "EDGE_WEIGHT_TYPE : EXPLICIT\n"
      << "EDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
      << "EDGE_WEIGHT_SECTION\n";
  for (int u = 0; u < n; ++u) {
    for (int v = 0; v < n; ++v) {
      if (v > 0) out << ' ';
      WriteNumber(out, instance.Cost(u, v));
    }
    out << "\n";
  }
  out << "GTSP_SET_SECTION\n";
  for (int c = 0; c < instance.num_clusters(); ++c) {
    out << c + 1;
    for (int v : instance.cluster(c)) out << ' ' << v + 1;
    out << " -1\n";
  }
  out << "EOF\n";
}

absl::StatusOr<std::vector<int>> ReadGtspTour(std::istream& in, const std::string& source) {
  Lexer lex(in, source);
  std::string key;
  std::string value;
  while (NextHeader(lex, key, value)) {
    if (key == "TOUR_SECTION") {
      std::vector<int> tour;
      while (true) {
        TASKSEQ_ASSIGN_OR_RETURN(const long v, lex.NextInteger("a vertex id or -1"));
        if (v == -1) return tour;
        if (v < 1 || v > kMaxDimension) {
          return lex.Error(absl::StrCat("vertex id ", v, " is out of range"));
        }
        tour.push_back(static_cast<int>(v - 1));
      }
    }
    if (key == "EOF") break;
  }
  return lex.Error("no TOUR_SECTION");
}

absl::StatusOr<std::vector<int>> ReadGtspTourFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the file"));
  return ReadGtspTour(in, path);
}

void WriteGtspTour(const std::string& name, const std::vector<int>& vertices, double cost,
                   std::ostream& out) {
  out << "NAME : " << name << ".tour\n"
      << "COMMENT : Length = ";
  WriteNumber(out, cost);
  out << "\nCOMMENT : Found by taskseq\n"
      << "TYPE : TOUR\n"
      << "DIMENSION : " << vertices.size() << "\n"
      << "TOUR_SECTION\n";
  for (int v : vertices) out << v + 1 << "\n";
  out << "-1\nEOF\n";
}

}  // namespace taskseq::gtsp
