#include "typed_planner.hpp"

namespace sceto_examples::planner_detail {

std::unique_ptr<ScenarioPlanner> make_team_planner(const Scenario& scenario) {
  static_assert(max_team_size == 4 && team_modes_per_axis == 8, "instantiate every supported team size");
  using Robot = sceto::SingleIntegrator<2>;
  using Basis = sceto::CosineBasis<2, team_modes_per_axis>;
  if (scenario.robots.front().dynamics != DynamicsKind::single_integrator || scenario.modes_per_axis != team_modes_per_axis) {
    throw InputError("the programs plan teams of single integrators with " + std::to_string(team_modes_per_axis) +
                     " modes per axis only");
  }
  switch (scenario.robots.size()) {
    case 2: return std::make_unique<TypedPlanner<sceto::Team<Robot, 2>, Basis>>(scenario);
    case 3: return std::make_unique<TypedPlanner<sceto::Team<Robot, 3>, Basis>>(scenario);
    case 4: return std::make_unique<TypedPlanner<sceto::Team<Robot, 4>, Basis>>(scenario);
    default:
      throw InputError("robots: the programs plan teams of 2 to " + std::to_string(max_team_size) + " robots, got " +
                       std::to_string(scenario.robots.size()));
  }
}

}  // namespace sceto_examples::planner_detail
