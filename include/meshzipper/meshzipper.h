// The whole public API of meshzipper at a glance.
#pragma once

#include <meshzipper/errors.h>
#include <meshzipper/io.h>
#include <meshzipper/mesh.h>
#include <meshzipper/params.h>
#include <meshzipper/scan.h>
#include <meshzipper/types.h>
#include <meshzipper/validation.h>
#include <meshzipper/virtual_scanner.h>
#include <meshzipper/zipper.h>
