#include "typed_planner.hpp"

namespace sceto_examples::planner_detail {

std::unique_ptr<ScenarioPlanner> make_double_integrator_planner(const Scenario& scenario) {
  return planner_for_model<sceto::DoubleIntegrator<2>>(scenario);
}

}  // namespace sceto_examples::planner_detail
