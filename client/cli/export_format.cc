#include "client/cli/export_format.h"

#include <cstdio>
#include <string>

#include "client/cli/session_format.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

nlohmann::ordered_json FruitToJson(const v1::Fruit& fruit) {
  nlohmann::ordered_json position = nlohmann::ordered_json::array();
  for (double v : fruit.position()) position.push_back(v);
  return {{"id", fruit.id()},
          {"position", position},
          {"diameter_m", fruit.diameter_m()},
          {"diameter_sigma_m", fruit.diameter_sigma_m()},
          {"tree", fruit.tree()},
          {"observations", fruit.observations()},
          {"identity", fruit.identity()}};
}

nlohmann::ordered_json IdentityToJson(const v1::FruitIdentity& identity) {
  nlohmann::ordered_json members = nlohmann::ordered_json::array();
  for (const v1::IdentityMember& m : identity.members()) {
    members.push_back({{"session", m.session()}, {"fruit", m.fruit()}});
  }
  nlohmann::ordered_json links = nlohmann::ordered_json::array();
  for (const v1::IdentityLink& l : identity.links()) {
    links.push_back({{"from", l.from()}, {"to", l.to()}, {"confidence", l.confidence()}});
  }
  return {{"id", identity.id()}, {"members", members}, {"links", links}};
}

// RFC 4180 quoting, only where needed.
std::string CsvField(const std::string& value) {
  if (value.find_first_of(",\"\r\n") == std::string::npos) return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string Number(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.9g", value);
  return buffer;
}

}  // namespace

nlohmann::ordered_json ExportToJson(const v1::ExportResponse& response) {
  nlohmann::ordered_json sessions = nlohmann::ordered_json::array();
  for (const v1::ExportSession& s : response.sessions()) {
    nlohmann::ordered_json fruits = nlohmann::ordered_json::array();
    for (const v1::Fruit& f : s.fruits()) fruits.push_back(FruitToJson(f));
    sessions.push_back({{"id", s.session().id()},
                        {"date", s.session().date()},
                        {"state", SessionStateName(s.session().state())},
                        {"fruits", fruits}});
  }
  nlohmann::ordered_json identities = nlohmann::ordered_json::array();
  for (const v1::FruitIdentity& i : response.identities()) {
    identities.push_back(IdentityToJson(i));
  }
  return {{"orchard", response.orchard()}, {"sessions", sessions}, {"identities", identities}};
}

void WriteExportCsv(const v1::ExportResponse& response, std::ostream& out) {
  out << "orchard,session,date,fruit,x,y,z,diameter_m,diameter_sigma_m,tree,observations,"
         "identity\n";
  for (const v1::ExportSession& s : response.sessions()) {
    for (const v1::Fruit& f : s.fruits()) {
      out << CsvField(response.orchard()) << ',' << CsvField(s.session().id()) << ','
          << CsvField(s.session().date()) << ',' << CsvField(f.id());
      for (int i = 0; i < 3; ++i) {
        out << ',' << (i < f.position_size() ? Number(f.position(i)) : "");
      }
      out << ',' << Number(f.diameter_m()) << ',' << Number(f.diameter_sigma_m()) << ','
          << CsvField(f.tree()) << ',' << f.observations() << ',' << CsvField(f.identity()) << '\n';
    }
  }
}

}  // namespace orchard::cli
