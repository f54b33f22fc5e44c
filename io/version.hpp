#pragma once
// The version of Malha these libraries are (CMake's project version), as `malha --version`,
// every run summary and every VTU and PVD file state it.
namespace malha::io {

const char* version();

}  // namespace malha::io
