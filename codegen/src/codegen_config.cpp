#include "codegen_config.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <string_view>
#include <vector>

namespace hitflux::codegen {
namespace {

constexpr std::array<std::string_view, 8> kKeys = {
    "name", "base", "tip", "tool_xyz", "tool_rpy", "namespace", "acceleration_limits", "jerk_limits"};

// C++20 keywords and alternative tokens, which cannot be identifiers.
// clang-format off
constexpr std::string_view kCppKeywords[] = {
    "alignas",   "alignof",      "and",          "and_eq",        "asm",         "auto",
    "bitand",    "bitor",        "bool",         "break",         "case",        "catch",
    "char",      "char8_t",      "char16_t",     "char32_t",      "class",       "compl",
    "concept",   "const",        "consteval",    "constexpr",     "constinit",   "const_cast",
    "continue",  "co_await",     "co_return",    "co_yield",      "decltype",    "default",
    "delete",    "do",           "double",       "dynamic_cast",  "else",        "enum",
    "explicit",  "export",       "extern",       "false",         "float",       "for",
    "friend",    "goto",         "if",           "inline",        "int",         "long",
    "mutable",   "namespace",    "new",          "noexcept",      "not",         "not_eq",
    "nullptr",   "operator",     "or",           "or_eq",         "private",     "protected",
    "public",    "register",     "reinterpret_cast", "requires",  "return",      "short",
    "signed",    "sizeof",       "static",       "static_assert", "static_cast", "struct",
    "switch",    "template",     "this",         "thread_local",  "throw",       "true",
    "try",       "typedef",      "typeid",       "typename",      "union",       "unsigned",
    "using",     "virtual",      "void",         "volatile",      "wchar_t",     "while",
    "xor",       "xor_eq"};
// clang-format on

bool is_identifier(std::string_view text) {
  if (text.empty()) return false;
  const auto is_alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!is_alpha(text.front()) && text.front() != '_') return false;
  for (const char c : text) {
    if (!is_alpha(c) && !is_digit(c) && c != '_') return false;
  }
  for (const std::string_view keyword : kCppKeywords) {
    if (text == keyword) return false;
  }
  return true;
}

bool is_qualified_namespace(std::string_view text) {
  for (;;) {
    const std::size_t separator = text.find("::");
    if (!is_identifier(text.substr(0, separator))) return false;
    if (separator == std::string_view::npos) return true;
    text.remove_prefix(separator + 2);
  }
}

std::string_view trim(std::string_view text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

class ConfigReader {
 public:
  explicit ConfigReader(const std::string& path) : path_(path) {}

  CodegenConfig read() {
    std::ifstream in(path_);
    if (!in) throw ModelError("cannot open config file '" + path_ + "'");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      parse_line(line, number);
    }
    if (in.bad()) throw ModelError("cannot read config file '" + path_ + "'");

    for (const char* required : {"name", "base", "tip"}) {
      if (values_.find(required) == values_.end()) {
        throw ModelError("config '" + path_ + "': missing required key '" + required + "'");
      }
    }
    CodegenConfig config;
    config.name = values_.at("name").text;
    config.chain.base_link = values_.at("base").text;
    config.chain.tip_link = values_.at("tip").text;
    if (values_.count("tool_xyz")) config.chain.tool_xyz = vector_value("tool_xyz");
    if (values_.count("tool_rpy")) config.chain.tool_rpy = vector_value("tool_rpy");
    if (values_.count("acceleration_limits")) {
      config.acceleration_limits = positive_numbers("acceleration_limits");
    }
    if (values_.count("jerk_limits")) config.jerk_limits = positive_numbers("jerk_limits");
    config.cpp_namespace = values_.count("namespace") ? values_.at("namespace").text
                                                      : "hitflux::robots::" + config.name;
    for (const auto& [key, value] : values_) config.given.emplace(key, value.text);
    return config;
  }

 private:
  struct Value {
    std::string text;
    int line = 0;
  };

  [[noreturn]] void fail(int line, const std::string& message) const {
    throw ModelError("config '" + path_ + "' line " + std::to_string(line) + ": " + message);
  }

  void parse_line(std::string_view line, int number) {
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) return;
    const std::size_t equals = line.find('=');
    if (equals == std::string_view::npos) fail(number, "expected 'key = value'");
    const std::string key(trim(line.substr(0, equals)));
    const std::string value(trim(line.substr(equals + 1)));
    bool known = false;
    for (const std::string_view k : kKeys) known = known || k == key;
    if (!known) fail(number, "unknown key '" + key + "'");
    if (const auto previous = values_.find(key); previous != values_.end()) {
      fail(number, "duplicate key '" + key + "' (first given on line " +
                       std::to_string(previous->second.line) + ")");
    }
    if (value.empty()) fail(number, "key '" + key + "' has no value");
    if (key == "name" && !is_identifier(value)) {
      fail(number, "name '" + value + "' is not a C++ identifier");
    }
    if (key == "namespace" && !is_qualified_namespace(value)) {
      fail(number, "namespace '" + value + "' is not a C++ namespace name (a::b::c)");
    }
    if ((key == "base" || key == "tip") && value.find_first_of(" \t") != std::string::npos) {
      fail(number, "link name '" + value + "' contains white space");
    }
    values_[key] = {value, number};
    if (key == "tool_xyz" || key == "tool_rpy") vector_value(key);
    if (key == "acceleration_limits" || key == "jerk_limits") positive_numbers(key);
  }

  /// One finite number > 0 per joint (the count is checked against the chain later).
  std::vector<double> positive_numbers(const std::string& key) const {
    std::vector<double> numbers = numbers_of(key);
    for (std::size_t i = 0; i < numbers.size(); ++i) {
      if (!(numbers[i] > 0.0)) {
        fail(values_.at(key).line, key + " entry " + std::to_string(i + 1) + " (joint " +
                                       std::to_string(i + 1) + ") must be > 0");
      }
    }
    return numbers;
  }

  Eigen::Vector3d vector_value(const std::string& key) const {
    const std::vector<double> numbers = numbers_of(key);
    if (numbers.size() != 3) {
      fail(values_.at(key).line, key + " needs 3 numbers, got " + std::to_string(numbers.size()));
    }
    return {numbers[0], numbers[1], numbers[2]};
  }

  std::vector<double> numbers_of(const std::string& key) const {
    const Value& value = values_.at(key);
    std::vector<double> numbers;
    std::string_view rest = value.text;
    while (!(rest = trim(rest)).empty()) {
      const std::size_t end = rest.find_first_of(" \t");
      const std::string_view token = rest.substr(0, end);
      // from_chars takes no leading '+'.
      const std::string_view digits =
          token.size() > 1 && token[0] == '+' && token[1] != '-' ? token.substr(1) : token;
      double number = 0.0;
      const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), number);
      if (result.ec != std::errc() || result.ptr != digits.data() + digits.size() ||
          !std::isfinite(number)) {
        fail(value.line, "malformed number '" + std::string(token) + "' in " + key);
      }
      numbers.push_back(number);
      rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end);
    }
    return numbers;
  }

  const std::string& path_;
  std::map<std::string, Value> values_;
};

}  // namespace

CodegenConfig read_codegen_config(const std::string& path) { return ConfigReader(path).read(); }

}  // namespace hitflux::codegen
