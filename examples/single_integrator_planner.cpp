#include "typed_planner.hpp"

namespace sceto_examples::planner_detail {

std::unique_ptr<ScenarioPlanner> make_single_integrator_planner(const Scenario& scenario) {
  return planner_for_model<sceto::SingleIntegrator<2>>(scenario);
}

}  // namespace sceto_examples::planner_detail
