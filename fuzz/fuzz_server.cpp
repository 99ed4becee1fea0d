// SceneService requests without HTTP (og/server/scene_service.hpp), on the study scene of the
// server tests: the first byte picks the endpoint, the rest is its body or parameter.
//   0 POST /api/query body   1 POST /api/plan body   2 GET /api/cloud?max_points=
//   3 decodeCloud (the cloud layout)                  4 GET /api/nodes/{id}/leaves
// Expected refusals: RequestError (4xx/5xx answers), a JSON parse or type error (the server
// answers 400), InputError.
#include <charconv>

#include "../tests/server/server_fixtures.hpp"
#include "fuzz_common.hpp"
#include "og/server/scene_service.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const og::SceneService& service = og::server_test::studyService();
  const std::string body(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 5) {
      case 0:
      case 1: {
        const nlohmann::json request = nlohmann::json::parse(body, nullptr, false);
        if (request.is_discarded()) return 0;  // the server's "malformed JSON" (400)
        og::fuzz::use(data[0] % 5 == 0 ? service.query(request) : service.plan(request));
        break;
      }
      case 2:
        og::fuzz::use(service.cloudBytes(og::parseMaxPoints(body)));
        break;
      case 3:
        og::fuzz::use(og::decodeCloud(body));
        break;
      case 4: {
        std::uint32_t id = 0;
        const auto [p, ec] = std::from_chars(body.data(), body.data() + body.size(), id);
        if (ec != std::errc{}) return 0;
        if (const auto leaves = service.leavesJson(id)) og::fuzz::use(leaves->dump());
        if (const auto index = service.graph().findNode(id)) og::fuzz::use(service.leafBoxes(*index));
        break;
      }
    }
  } catch (const og::RequestError&) {
  } catch (const nlohmann::json::exception&) {
  } catch (const og::InputError&) {
  }
  return 0;
}
