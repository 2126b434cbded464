// The built-in readers, each defined in its own file.
#pragma once

#include "engine/io/reader.h"

namespace saccade::io {

ReaderFormat RawReaderFormat();
ReaderFormat DatReaderFormat();
ReaderFormat Aedat4ReaderFormat();
ReaderFormat Aedat3ReaderFormat();
ReaderFormat Aedat2ReaderFormat();
ReaderFormat Hdf5ReaderFormat();
ReaderFormat NpyReaderFormat();
ReaderFormat TextReaderFormat();
ReaderFormat CacheReaderFormat();

}  // namespace saccade::io
