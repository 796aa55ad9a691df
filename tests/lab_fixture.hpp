#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sceto/sceto.hpp>

namespace sceto_test {

// The 13 obstacles of the SC-ETO paper's cluttered lab, from the fixture copied from the
// authors' experiment data (columns name, center, half extents, theta, p, buffer).
inline std::vector<sceto::ObstacleBarrier<2>> cluttered_lab_obstacles() {
  const std::string path = std::string(SCETO_TEST_FIXTURES) + "/cluttered_lab_obstacles.csv";
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  std::vector<sceto::ObstacleBarrier<2>> obstacles;
  std::string line;
  bool header_seen = false;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    std::stringstream row(line);
    std::string name, field;
    std::getline(row, name, ',');
    std::vector<double> values;
    while (std::getline(row, field, ',')) values.push_back(std::stod(field));
    if (values.size() != 7) throw std::runtime_error(path + ": malformed row: " + line);
    obstacles.emplace_back(sceto::SuperellipseBarrier<2>({values[0], values[1]}, {values[2], values[3]}, values[4],
                                                          values[5], values[6], name));
  }
  return obstacles;
}

}  // namespace sceto_test
