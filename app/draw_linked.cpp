// draw_api() for the programs that link the drawing code in (bc_app: the tests, the benchmarks):
// nothing to load.
#include "app/draw_api.hpp"

namespace bc {

const DrawApi& draw_api() { return draw_library(); }

}  // namespace bc
