// The app library's anchor translation unit; jobs live in one file each beside it.
#include "memsnav/app/request.hpp"
