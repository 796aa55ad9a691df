#include "scenario_planner.hpp"

#include "typed_planner.hpp"

namespace sceto_examples {

std::unique_ptr<ScenarioPlanner> make_planner(const Scenario& scenario) {
  if (scenario.robots.size() > 1) return planner_detail::make_team_planner(scenario);
  if (scenario.robots.front().dynamics == DynamicsKind::single_integrator) {
    return planner_detail::make_single_integrator_planner(scenario);
  }
  return planner_detail::make_double_integrator_planner(scenario);
}

}  // namespace sceto_examples
