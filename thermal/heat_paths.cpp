// placeholder until the thermal module lands
namespace gransol::thermal { int heat_paths_placeholder = 0; }
