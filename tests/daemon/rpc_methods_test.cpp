// RpcMethods: one table of the control protocol's methods; dispatch, "method not found" listing
// the table, refusal while stopping, a transport's own method listed but never run.
#include "daemon/rpc_methods.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {
namespace {

RpcMethods table() {
  RpcMethods methods;
  methods.add("a.get", [](const RpcCall& call) { return nlohmann::json{{"got", call.params}}; });
  methods.add(
      "a.start", [](const RpcCall&) { return nlohmann::json("started"); }, true);
  methods.add_transport("events.subscribe");
  return methods;
}

RpcCall call(const std::string& method) {
  RpcCall c;
  c.method = method;
  c.params = nlohmann::json::object({{"x", 1}});
  return c;
}

TEST(RpcMethods, DispatchesByNameAndListsTheTableWhenNotFound) {
  const RpcMethods methods = table();
  EXPECT_EQ(methods.dispatch(call("a.get"), false)["got"]["x"], 1);
  EXPECT_EQ(methods.names(), (std::vector<std::string>{"a.get", "a.start", "events.subscribe"}));
  for (const char* name : {"a.explode", "events.subscribe"}) {
    try {
      methods.dispatch(call(name), false);
      ADD_FAILURE() << name << " was dispatched";
    } catch (const RpcError& e) {
      EXPECT_EQ(e.code(), rpc_code::method_not_found);
      EXPECT_EQ(std::string(e.what()), std::string("method not found: '") + name +
                                           "' (methods: a.get, a.start, events.subscribe)");
    }
  }
}

TEST(RpcMethods, MethodsThatStartWorkAreRefusedWhileStopping) {
  const RpcMethods methods = table();
  EXPECT_EQ(methods.dispatch(call("a.start"), false), "started");
  try {
    methods.dispatch(call("a.start"), true);
    ADD_FAILURE() << "a.start ran while stopping";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), rpc_code::wrong_state);
  }
  EXPECT_NO_THROW(methods.dispatch(call("a.get"), true));
}

TEST(RpcMethods, AMethodRegisteredTwiceIsAProgrammingError) {
  RpcMethods methods = table();
  EXPECT_THROW(methods.add("a.get", [](const RpcCall&) { return nlohmann::json(); }),
               std::logic_error);
}

}  // namespace
}  // namespace zipfab::daemon
