#include "malha/io/version.hpp"

namespace malha::io {

const char* version() { return MALHA_VERSION_STRING; }

}  // namespace malha::io
