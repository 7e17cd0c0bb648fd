/* Must NOT compile with RTD_SCALAR_STRUCT: proves that the struct-scalar check catches a raw
 * arithmetic operator on a real (make check-struct expects this file to fail). */
#include "rtd/real.h"

rtd_real_t rtd_bad_scale(rtd_real_t a, rtd_real_t b);
rtd_real_t rtd_bad_scale(rtd_real_t a, rtd_real_t b) { return a * b; }
