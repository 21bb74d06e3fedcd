// Contact-query kernels: ContactQuery::Compute on the Allegro hand + ball task at its start
// configuration, with and without contact Jacobians.
#include <benchmark/benchmark.h>

#include <string>

#include "contactplan/contact/contact_query.h"
#include "contactplan/model/task.h"

namespace {

using contactplan::contact::ContactQuery;
using contactplan::contact::ContactSet;

void BM_ContactComputeAllegro(benchmark::State& state) {
  const bool with_jacobian = state.range(0) != 0;
  const auto model = contactplan::model::Model::Load(contactplan::model::ParseTaskFile(
      std::string(CONTACTPLAN_SOURCE_DIR) + "/tasks/allegro_hand_ball.yaml"));
  const ContactQuery query(model);
  contactplan::model::Data data(model);
  ContactSet contacts;
  query.Compute(&data, &contacts, with_jacobian);
  for (auto _ : state) {
    query.Compute(&data, &contacts, with_jacobian);
    benchmark::DoNotOptimize(contacts.begin());
  }
  state.counters["contacts"] = contacts.size();
  state.counters["candidate_pairs"] = static_cast<double>(query.candidate_pairs().size());
}
BENCHMARK(BM_ContactComputeAllegro)->ArgName("with_jacobian")->Arg(1)->Arg(0);

}  // namespace

BENCHMARK_MAIN();
