#include "mmh/fleet/messages.hpp"

#include <ctime>
#include <fstream>
#include <map>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validator.hpp>

#include "mmh/common/error.hpp"

namespace mmh::fleet {

struct MessageValidator::Impl {
  std::map<std::string, valijson::Schema> schemas;
};

MessageValidator::MessageValidator(const std::string& schema_dir) {
  auto impl = std::make_shared<Impl>();
  for (const std::string& topic : vdaTopics()) {
    const std::string path = schema_dir + "/" + topic + ".schema.json";
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the " + topic + " message's JSON Schema");
    Json doc;
    try {
      doc = Json::parse(in);
      valijson::SchemaParser parser;
      valijson::adapters::NlohmannJsonAdapter adapter(doc);
      parser.populateSchema(adapter, impl->schemas[topic]);
    } catch (const std::exception& e) {
      throw InputError(path + ": not a JSON Schema: " + e.what());
    }
  }
  impl_ = std::move(impl);
}

std::string MessageValidator::check(const std::string& topic, const Json& msg) const {
  const auto it = impl_->schemas.find(topic);
  if (it == impl_->schemas.end()) return "no schema for the topic '" + topic + "'";
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter adapter(msg);
  if (validator.validate(it->second, adapter, &results)) return "";
  // The deepest violation says most: valijson lists the enclosing ones first.
  std::string out;
  valijson::ValidationResults::Error e;
  int n = 0;
  while (results.popError(e) && n < 3) {
    std::string where;
    for (const std::string& p : e.context) {
      if (p == "<root>") continue;
      where += (!p.empty() && p[0] == '[') ? p : (where.empty() ? "" : ".") + p;
    }
    // Drop the brackets valijson puts round property names.
    std::string clean;
    for (std::size_t i = 0; i < where.size(); ++i) {
      if (where[i] == '[' && i + 1 < where.size() && where[i + 1] == '"') {
        const std::size_t close = where.find("\"]", i + 2);
        if (close != std::string::npos) {
          clean += (clean.empty() ? "" : ".") + where.substr(i + 2, close - i - 2);
          i = close + 1;
          continue;
        }
      }
      clean += where[i];
    }
    out += (out.empty() ? "" : "; ") + (clean.empty() ? std::string("message") : clean) + ": " +
           e.description;
    ++n;
  }
  return out.empty() ? "fails the " + topic + " schema" : out;
}

std::string isoTimestamp(std::chrono::system_clock::time_point t) {
  const std::time_t s = std::chrono::system_clock::to_time_t(t);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

Json VdaError::toJson() const {
  Json refs = Json::array();
  for (const auto& [k, v] : references)
    refs.push_back({{"referenceKey", k}, {"referenceValue", v}});
  return {{"errorType", type},
          {"errorReferences", refs},
          {"errorDescription", description},
          {"errorLevel", fatal ? "FATAL" : "WARNING"}};
}

}  // namespace mmh::fleet
