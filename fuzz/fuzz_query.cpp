// The deterministic utterance parser (og/query/parser.hpp QueryParser::parse), with and without
// a vocabulary. A plan it returns must be valid and survive its JSON round trip.
#include "fuzz_common.hpp"
#include "og/query/parser.hpp"
#include "og/query/query_plan.hpp"

namespace {

void check(const og::ParseResult& r) {
  if (!r) {
    og::fuzz::use(r.failure().reason);
    return;
  }
  const og::QueryPlan& plan = r.plan();
  og::fuzz::use(og::formatPlan(plan));
  og::fuzz::use(og::describePlan(plan));
  og::fuzz::use(og::nounText(plan));
  // planFromJson throws InvalidPlan for a plan the parser should never have produced.
  const og::QueryPlan back = og::planFromJson(og::toJson(plan));
  if (!(back == plan)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const og::QueryParser plain;
  static const og::QueryParser with_vocabulary({"chair", "office chair", "table", "coffee table",
                                                "bed", "lamp", "nightstand", "door", "shelf",
                                                "tv stand", "trash can", "book", "cup"});
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  return og::fuzz::expectInputError([&] {
    check(plain.parse(text));
    check(with_vocabulary.parse(text));
    og::fuzz::use(og::normalizeText(text));
  });
}
