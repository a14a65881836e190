// sparring: the game client. A practice match against the AI with click-and-drag
// control (left mouse: left hand, right mouse: right hand; drag onto the opponent to
// punch there), networked matches, replays and the lab's viewers, as screens
// (screens.h) in one window (client_app.h).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/asset_error.h"
#include "game/client/client_app.h"
#include "game/client/client_options.h"
#include "net/join_password.h"

using namespace sparring;
using namespace sparring::client;

int main(int argc, char** argv) {
  ClientOptions o;
  loadClientConfig(o);
  CLI::App app{"sparring: physics boxing against the AI. Left mouse drags the left hand, right mouse the right "
               "hand; drag onto the opponent to punch there. G guard, P pause, R rematch, 1-5 speed, F1 debug, F5 save a replay, M sound."};
  declareClientOptions(app, o);
  CLI11_PARSE(app, argc, argv);
  if (const std::string problem = checkClientOptions(o); !problem.empty()) {
    std::fprintf(stderr, "sparring: %s\n", problem.c_str());
    return 2;
  }

  std::vector<ScriptEvent> script;
  Content content;
  try {
    if (!o.script.empty()) script = loadInputScript(o.script);
    if (!o.passwordFile.empty()) o.net.player.password = net::readPasswordFile(o.passwordFile);
    content = o.content.load();
  } catch (const AssetError& e) {
    std::fprintf(stderr, "sparring: broken asset: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 2;
  }

  try {
    ClientApp client(o, content, std::move(script));
    return client.run();
  } catch (const WindowError& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring: %s\n", e.what());
    return 1;
  }
}
