// Fake FRI client SDK version 1.15 (hitflux tests).
#pragma once
#define FRI_CLIENT_VERSION_MAJOR 1
#define FRI_CLIENT_VERSION_MINOR 15
