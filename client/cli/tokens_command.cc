// orchard tokens create --role R [--orchard NAME] [--name N] | list | delete ID
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "orchard/v1/token.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct TokensArgs {
  std::string id;
  std::string role;
  std::string orchard;
  std::string name;
};

v1::Role ParseRole(const std::string& role) {
  if (role == "viewer") return v1::ROLE_VIEWER;
  if (role == "uploader") return v1::ROLE_UPLOADER;
  if (role == "admin") return v1::ROLE_ADMIN;
  return v1::ROLE_UNSPECIFIED;
}

std::string RoleName(v1::Role role) {
  switch (role) {
    case v1::ROLE_VIEWER:
      return "viewer";
    case v1::ROLE_UPLOADER:
      return "uploader";
    case v1::ROLE_ADMIN:
      return "admin";
    default:
      return "unspecified";
  }
}

nlohmann::json TokenToJson(const v1::Token& t) {
  return {{"id", t.id()},
          {"name", t.name()},
          {"role", RoleName(t.role())},
          {"orchard", t.orchard()},
          {"create_time", FormatTimestamp(t.create_time())}};
}

int RunCreate(const GlobalOptions& global, const TokensArgs& args) {
  ClientContext context(global);
  auto stub = v1::TokenService::NewStub(context.channel());
  v1::CreateTokenRequest request;
  request.set_name(args.name);
  request.set_role(ParseRole(args.role));
  request.set_orchard(args.orchard);
  v1::CreateTokenResponse response;
  context.Check(stub->CreateToken(context.Unary().get(), request, &response), "create token");
  if (global.json) {
    nlohmann::json j = TokenToJson(response.token());
    j["secret"] = response.secret();
    PrintJson(j, std::cout);
  } else {
    std::cout << "token " << response.token().id() << " (" << RoleName(response.token().role())
              << (response.token().orchard().empty() ? ""
                                                     : ", orchard " + response.token().orchard())
              << ")\n"
              << response.secret() << "\n";
    std::cerr << "store the secret now: it cannot be read again\n";
  }
  return kExitOk;
}

int RunList(const GlobalOptions& global, const TokensArgs&) {
  ClientContext context(global);
  auto stub = v1::TokenService::NewStub(context.channel());
  v1::ListTokensResponse response;
  context.Check(stub->ListTokens(context.Unary().get(), v1::ListTokensRequest(), &response),
                "list tokens");
  if (global.json) {
    nlohmann::json tokens = nlohmann::json::array();
    for (const v1::Token& t : response.tokens()) tokens.push_back(TokenToJson(t));
    PrintJson({{"tokens", tokens}}, std::cout);
    return kExitOk;
  }
  Table table({"ID", "NAME", "ROLE", "ORCHARD", "CREATED"});
  for (const v1::Token& t : response.tokens()) {
    table.AddRow({t.id(), t.name(), RoleName(t.role()), t.orchard().empty() ? "*" : t.orchard(),
                  FormatTimestamp(t.create_time())});
  }
  table.Print(std::cout);
  return kExitOk;
}

int RunDelete(const GlobalOptions& global, const TokensArgs& args) {
  ClientContext context(global);
  auto stub = v1::TokenService::NewStub(context.channel());
  v1::DeleteTokenRequest request;
  request.set_id(args.id);
  v1::DeleteTokenResponse response;
  context.Check(stub->DeleteToken(context.Unary().get(), request, &response),
                "delete token " + args.id);
  if (global.json) {
    PrintJson({{"deleted", args.id}}, std::cout);
  } else {
    std::cout << "token " << args.id << " deleted\n";
  }
  return kExitOk;
}

using TokensRunner = int (*)(const GlobalOptions&, const TokensArgs&);

void Bind(CLI::App* cmd, const GlobalOptions& global, CommandAction& action,
          std::shared_ptr<TokensArgs> args, TokensRunner run) {
  cmd->callback([&action, &global, args, run] {
    action = [&global, args, run] { return run(global, *args); };
  });
}

}  // namespace

void AddTokensCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<TokensArgs>();
  CLI::App* tokens = app.add_subcommand("tokens", "API tokens (admin)");
  tokens->require_subcommand(1);

  CLI::App* create = tokens->add_subcommand("create", "create a token; prints its secret once");
  create->add_option("--role", args->role, "what the token may do")
      ->required()
      ->check(CLI::IsMember({"viewer", "uploader", "admin"}));
  create->add_option("--orchard", args->orchard, "limit the token to one orchard");
  create->add_option("--name", args->name, "a label for the token");
  Bind(create, global, action, args, RunCreate);

  CLI::App* list = tokens->add_subcommand("list", "tokens (never their secrets)");
  Bind(list, global, action, args, RunList);

  CLI::App* del = tokens->add_subcommand("delete", "revoke a token");
  del->add_option("id", args->id, "token id")->required();
  Bind(del, global, action, args, RunDelete);
}

}  // namespace orchard::cli
