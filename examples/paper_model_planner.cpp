// The planners of a build configured with -DSCETO_PLANNER_MODELS=paper: the SC-ETO paper's
// model only, a single integrator with 8 modes per axis. It compiles one solver instantiation
// instead of eleven, so a first plan is a short build away; every other scenario is refused
// with the option that builds its planner.

#include <string>

#include "typed_planner.hpp"

namespace sceto_examples::planner_detail {

namespace {

[[noreturn]] void refuse(const std::string& what) {
  throw InputError(what + " needs the programs built for every model (configure with "
                   "-DSCETO_PLANNER_MODELS=all); this build plans a single integrator with 8 modes per axis only");
}

}  // namespace

std::unique_ptr<ScenarioPlanner> make_single_integrator_planner(const Scenario& scenario) {
  if (scenario.modes_per_axis != 8) refuse("modes_per_axis " + std::to_string(scenario.modes_per_axis));
  return std::make_unique<TypedPlanner<sceto::SingleIntegrator<2>, sceto::CosineBasis<2, 8>>>(scenario);
}

std::unique_ptr<ScenarioPlanner> make_double_integrator_planner(const Scenario&) { refuse("a double integrator"); }

std::unique_ptr<ScenarioPlanner> make_team_planner(const Scenario& scenario) {
  refuse("a team of " + std::to_string(scenario.robots.size()) + " robots");
}

}  // namespace sceto_examples::planner_detail
