#pragma once
// Forwarding header: the legacy-folder format lives in memsnav/io/formats/legacy.hpp.
#include "memsnav/io/formats/legacy.hpp"
