#include "histories.hpp"

#include "atomic_file.hpp"
#include "hdf5_file.hpp"

#include <fmt/format.h>

#include <iterator>
#include <stdexcept>

namespace fdemcl {

namespace fs = std::filesystem;

std::size_t Histories::add(const std::string& name) {
  series.emplace_back(name, std::vector<double>{});
  return series.size() - 1;
}

namespace {

// HDF5 would quietly read "a//b" as "a/b" and "/a" as absolute, which then disagrees with the
// CSV column name; reject such names instead.
void check_series_name(const std::string& name, const fs::path& file) {
  if (name.empty() || name.front() == '/' || name.back() == '/' ||
      name.find("//") != std::string::npos)
    throw std::invalid_argument(fmt::format(
        "{}: series name '{}': expected a path like \"monitor/A/vx\"", file.string(), name));
}

void check_histories(const Histories& histories, const fs::path& file) {
  for (const auto& [name, values] : histories.series) {
    check_series_name(name, file);
    if (values.size() != histories.time.size())
      throw std::invalid_argument(fmt::format("{}: series '{}' has {} values for {} times",
                                              file.string(), name, values.size(),
                                              histories.time.size()));
  }
}

void write_histories_h5(const fs::path& tmp, const fs::path& file, const Histories& histories,
                        const Attributes& attributes) {
  h5::File h5 = h5::File::create(tmp, file);
  h5.write_vector("time", histories.time);
  for (const auto& [name, values] : histories.series)
    h5.write_vector(name, values);
  for (const auto& [key, value] : attributes)
    h5.write_attribute(key, value);
  h5.close();
}

std::string csv_column(std::string name) {
  for (char& c : name)
    if (c == '/') c = '_';
  return name;
}

// A newline in an attribute would start a line that is neither a comment nor a row.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

void write_histories_csv(const fs::path& tmp, const fs::path& file, const Histories& histories,
                         const Attributes& attributes) {
  TextFile out(tmp, file);
  fmt::memory_buffer buffer;
  auto text = std::back_inserter(buffer);
  for (const auto& [key, value] : attributes)
    fmt::format_to(text, "# {}: {}\n", one_line(key), one_line(value));
  fmt::format_to(text, "time");
  for (const auto& series : histories.series)
    fmt::format_to(text, ",{}", csv_column(series.first));
  fmt::format_to(text, "\n");
  // "{}" is the shortest text that reads back to the same double ("0.1", not
  // "0.10000000000000001").
  for (std::size_t row = 0; row < histories.time.size(); ++row) {
    fmt::format_to(text, "{}", histories.time[row]);
    for (const auto& series : histories.series)
      fmt::format_to(text, ",{}", series.second[row]);
    buffer.push_back('\n');
    // Long runs make long files; hand the text over in pieces instead of holding it all.
    if (buffer.size() > (1u << 20)) {
      out.write({buffer.data(), buffer.size()});
      buffer.clear();
    }
  }
  out.write({buffer.data(), buffer.size()});
  out.close();
}

} // namespace

void write_histories(const fs::path& dir, const Histories& histories,
                     const Attributes& attributes) {
  const fs::path h5 = dir / "histories.h5";
  const fs::path csv = dir / "histories.csv";
  check_histories(histories, h5);
  write_atomically(
      h5, [&](const fs::path& tmp) { write_histories_h5(tmp, h5, histories, attributes); });
  write_atomically(
      csv, [&](const fs::path& tmp) { write_histories_csv(tmp, csv, histories, attributes); });
}

} // namespace fdemcl
