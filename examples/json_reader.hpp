#pragma once

// Strict reading of a JSON document: syntax errors by line and column, and every other
// complaint (unknown key, wrong type, value out of range) by the JSON path of the value, such
// as obstacles[3].half_extents[0], so that a user finds the mistake without guessing.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace sceto_examples {

// What is wrong with an input document, in words meant for its author.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses text as JSON. nlohmann reports the byte offset of the last character it read; the
// line and column are counted here from that offset so that the message points into the file.
inline nlohmann::json parse_json(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& error) {
    const std::size_t offset = std::min<std::size_t>(error.byte, text.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i + 1 < offset; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    const std::size_t column = offset > line_start ? offset - line_start : 1;
    // nlohmann's own text starts with its exception id and position; keep only the description.
    std::string description = error.what();
    const std::size_t cut = description.find("syntax error");
    description = cut == std::string::npos ? description : description.substr(cut);
    throw InputError("line " + std::to_string(line) + ", column " + std::to_string(column) + ": JSON " + description);
  }
}

// A value in a document together with its path, for checked access.
class JsonValue {
 public:
  JsonValue(const nlohmann::json& value, std::string path) : value_(&value), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const nlohmann::json& raw() const { return *value_; }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError((path_.empty() ? std::string("the document") : path_) + ": " + message);
  }

  // Requires an object whose keys are all in allowed.
  const JsonValue& expect_object(const std::vector<std::string>& allowed) const {
    if (!value_->is_object()) fail("must be an object, got " + type_name());
    for (const auto& item : value_->items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        std::string list;
        for (const auto& key : allowed) list += (list.empty() ? "" : ", ") + key;
        throw InputError("unknown key '" + child_path(item.key()) + "' (allowed here: " + list + ")");
      }
    }
    return *this;
  }

  bool has(const std::string& key) const { return value_->contains(key); }

  JsonValue at(const std::string& key) const {
    if (!value_->contains(key)) fail("the key '" + key + "' is required");
    return JsonValue((*value_)[key], child_path(key));
  }

  std::vector<JsonValue> elements() const {
    if (!value_->is_array()) fail("must be an array, got " + type_name());
    std::vector<JsonValue> result;
    for (std::size_t i = 0; i < value_->size(); ++i) {
      result.emplace_back((*value_)[i], path_ + "[" + std::to_string(i) + "]");
    }
    return result;
  }

  std::vector<JsonValue> elements(std::size_t count) const {
    std::vector<JsonValue> result = elements();
    if (result.size() != count) {
      fail("must have " + std::to_string(count) + " entries, got " + std::to_string(result.size()));
    }
    return result;
  }

  double number() const {
    if (!value_->is_number()) fail("must be a number, got " + type_name());
    return value_->get<double>();
  }

  long long integer() const {
    if (!value_->is_number_integer()) fail("must be an integer, got " + type_name());
    if (value_->is_number_unsigned() &&
        value_->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<long long>::max())) {
      fail("is too large");
    }
    return value_->get<long long>();
  }

  std::string string() const {
    if (!value_->is_string()) fail("must be a string, got " + type_name());
    return value_->get<std::string>();
  }

  std::string one_of(const std::vector<std::string>& choices) const {
    const std::string text = string();
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) {
      std::string list;
      for (const auto& choice : choices) list += (list.empty() ? "'" : ", '") + choice + "'";
      fail("must be one of " + list + ", got '" + text + "'");
    }
    return text;
  }

 private:
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  std::string type_name() const {
    if (value_->is_number_integer()) return "an integer";
    if (value_->is_number()) return "a number";
    if (value_->is_string()) return "a string";
    if (value_->is_boolean()) return "a boolean";
    if (value_->is_null()) return "null";
    if (value_->is_array()) return "an array";
    return "an object";
  }

  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace sceto_examples
