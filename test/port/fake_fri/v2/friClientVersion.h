// Fake FRI client SDK version 2.7 (hitflux tests).
#pragma once
#define FRI_CLIENT_VERSION_MAJOR 2
#define FRI_CLIENT_VERSION_MINOR 7
