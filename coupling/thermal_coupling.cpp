#include "app/simulation.hpp"
namespace gransol::app { class Simulation; }
int attach_thermal(gransol::app::Simulation&) { return 0; }
