#pragma once
// Forwarding header: the CSV format lives in memsnav/io/formats/csv.hpp.
#include "memsnav/io/formats/csv.hpp"
