#pragma once
// Forwarding header: the source registry is memsnav/io/sources.hpp.
#include "memsnav/io/sources.hpp"
