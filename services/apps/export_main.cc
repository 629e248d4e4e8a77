// satsim-export: one topic of a recording as CSV, one column per field (docs/recording.md).
//   satsim-export FILE --topic T --csv OUT [--from S] [--to S]
//   satsim-export FILE --list                     the topics and their columns
//   ... --spacecraft NAME|ID                      only that spacecraft's samples (a fleet: docs/scenario.md)
// Columns: t [s] (sim time), then every field of the type flattened in declaration order
// ("header.step", "p_NB_N[0]", "clock_written[1].count"), each headed "name [unit]" with the unit of the
// IDL comment or, failing that, of the name's suffix. Sequences get as many columns as their longest
// recorded sample; shorter samples leave them empty. The types come from the IDL stored in the
// recording, so an old recording exports with a newer build.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <list>
#include <map>
#include <unordered_map>

#include "idl_schema.h"
#include "recording.h"

using namespace satsim::recorder;

namespace {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

// Columns in first-seen order, a new column going right after its predecessor in the row that
// brought it (so the elements of a longer sequence land next to those of shorter ones).
class Columns {
 public:
  void Add(const std::vector<FlatValue>& row) {
    auto prev = order_.end();
    for (const auto& v : row) {
      auto it = index_.find(v.column);
      if (it == index_.end()) {
        auto pos = prev == order_.end() ? order_.begin() : std::next(prev);
        auto ins = order_.insert(pos, v.column);
        it = index_.emplace(v.column, ins).first;
        units_[v.column] = v.unit;
      }
      prev = it->second;
    }
  }
  std::vector<std::string> List() const { return {order_.begin(), order_.end()}; }
  const std::string& Unit(const std::string& c) const { return units_.at(c); }

 private:
  std::list<std::string> order_;
  std::unordered_map<std::string, std::list<std::string>::iterator> index_;
  std::unordered_map<std::string, std::string> units_;
};

std::string Heading(const std::string& column, const std::string& unit) {
  return unit.empty() ? column : column + " [" + unit + "]";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"satsim-export: a recorded topic as CSV"};
  std::string file, topic, csv;
  double from_s = -1e18, to_s = 1e18;
  bool list = false;
  app.add_option("file", file, "recording (record.db)")->required();
  app.add_option("--topic", topic, "topic name, e.g. satsim/plant/truth");
  app.add_option("--csv", csv, "output CSV file ('-' for stdout)");
  app.add_option("--from", from_s, "first sim time [s]");
  app.add_option("--to", to_s, "last sim time [s]");
  app.add_flag("--list", list, "list the topics and their columns");
  std::string spacecraft;
  app.add_option("--spacecraft", spacecraft, "only this spacecraft's samples: its name (a fleet's) or its id");
  CLI11_PARSE(app, argc, argv);
  try {
    const RecordingReader rec(file);
    const std::string idl = rec.Meta("idl");
    if (idl.empty()) throw RecordingError(file + ": the recording carries no IDL (meta 'idl')");
    const IdlSchema schema = IdlSchema::Parse(idl);
    const auto topics = rec.Topics();
    if (list) {
      for (const auto& t : topics) {
        const auto st = rec.Stats(t.id);
        std::printf("%s  %s  %llu messages\n", t.name.c_str(), t.type_name.c_str(),
                    static_cast<unsigned long long>(st.count));
      }
      return 0;
    }
    if (topic.empty() || csv.empty()) throw std::invalid_argument("--topic and --csv are required (or --list)");
    const TopicRow* row = nullptr;
    for (const auto& t : topics) {
      if (t.name == topic) row = &t;
    }
    if (!row) {
      std::string known;
      for (const auto& t : topics) known += (known.empty() ? "" : ", ") + t.name;
      throw std::invalid_argument("--topic '" + topic + "' is not in " + file + " (topics: " + known + ")");
    }
    // Sim times in int64 nanoseconds: a bound outside that range is an error, not an overflow.
    const auto time_ns = [&](const char* option, double v, int64_t unset) -> int64_t {
      if (!app.count(option)) return unset;
      if (!std::isfinite(v) || std::abs(v) > 9.2e9) {
        throw std::invalid_argument(std::string(option) + " " + std::to_string(v) +
                                    ": must be a finite sim time within +-9.2e9 s (int64 nanoseconds)");
      }
      return static_cast<int64_t>(std::llround(v * 1e9));
    };
    // --spacecraft: a name of the recording's fleet (meta 'spacecraft', {"sat1": 1, ...}) or an id.
    std::string only_id;
    if (app.count("--spacecraft")) {
      nlohmann::json fleet = nlohmann::json::parse(rec.Meta("spacecraft").empty() ? "{}" : rec.Meta("spacecraft"), nullptr, false);
      if (!fleet.is_object()) throw RecordingError(file + ": meta 'spacecraft' is not a JSON object");
      if (fleet.contains(spacecraft) && fleet[spacecraft].is_number_unsigned()) {
        only_id = std::to_string(fleet[spacecraft].get<unsigned>());
      } else if (!spacecraft.empty() && spacecraft.size() <= 5 &&
                 spacecraft.find_first_not_of("0123456789") == std::string::npos && std::stoul(spacecraft) >= 1 &&
                 std::stoul(spacecraft) <= 65535) {
        only_id = std::to_string(std::stoul(spacecraft));
      } else {
        std::string names;
        for (const auto& kv : fleet.items()) names += (names.empty() ? "" : ", ") + kv.key();
        throw std::invalid_argument("--spacecraft '" + spacecraft + "' is neither a spacecraft of " + file + " (" +
                                    (names.empty() ? "it records no fleet" : names) + ") nor an id in [1, 65535]");
      }
    }
    const auto wanted = [&](const std::vector<FlatValue>& values) {
      if (only_id.empty()) return true;
      for (const auto& v : values) {
        if (v.column == "spacecraft_id") return v.text == only_id;
      }
      return false;
    };
    const int64_t t0 = time_ns("--from", from_s, INT64_MIN);
    const int64_t t1 = time_ns("--to", to_s, INT64_MAX);
    if (t1 < t0) throw std::invalid_argument("--to is before --from");
    // Two passes, streamed (a recording may hold millions of rows): the columns first (a longer sequence
    // in a later row adds columns), then the rows.
    const auto decode = [&](const MessageRow& m) {
      try {
        return schema.Decode(row->type_name, m.payload.data(), m.payload.size());
      } catch (const IdlError& e) {
        throw IdlError("message at sim time " + std::to_string(m.sim_time_ns) + " ns, step " + std::to_string(m.step) +
                       ": " + e.what());
      }
    };
    Columns columns;
    size_t rows = 0;
    rec.ForEach(row->id, t0, t1, [&](const MessageRow& m) {
      const std::vector<FlatValue> values = decode(m);
      if (!wanted(values)) return;
      columns.Add(values);
      ++rows;
    });
    std::ofstream file_out;
    if (csv != "-") {
      file_out.open(csv);
      if (!file_out) throw std::runtime_error("cannot write " + csv);
    }
    std::ostream& out = csv == "-" ? std::cout : file_out;
    const auto cols = columns.List();
    out << "t [s]";
    for (const auto& c : cols) out << ',' << CsvField(Heading(c, columns.Unit(c)));
    out << '\n';
    std::unordered_map<std::string, size_t> pos;
    for (size_t i = 0; i < cols.size(); ++i) pos[cols[i]] = i;
    std::vector<const std::string*> cells(cols.size());
    char tbuf[32];
    rec.ForEach(row->id, t0, t1, [&](const MessageRow& m) {
      const std::vector<FlatValue> values = decode(m);
      if (!wanted(values)) return;
      std::fill(cells.begin(), cells.end(), nullptr);
      for (const auto& v : values) cells[pos.at(v.column)] = &v.text;
      std::snprintf(tbuf, sizeof tbuf, "%.9f", static_cast<double>(m.sim_time_ns) * 1e-9);
      out << tbuf;
      for (const auto* c : cells) out << ',' << (c ? CsvField(*c) : "");
      out << '\n';
      if (!out) throw std::runtime_error("writing " + csv + " failed (" + std::strerror(errno) + ")");
    });
    out.flush();
    if (!out) throw std::runtime_error("writing " + csv + " failed");
    if (csv != "-") {
      file_out.close();
      if (!file_out) throw std::runtime_error("closing " + csv + " failed (" + std::strerror(errno) + ")");
      std::printf("%s: %zu rows, %zu columns -> %s\n", topic.c_str(), rows, cols.size() + 1, csv.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim-export: %s\n", e.what());
    return 2;
  }
}
