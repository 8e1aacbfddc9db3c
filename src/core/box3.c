#include "core/box3.h"

#include <math.h>

vw_box3 vw_box3_empty(void) {
    return (vw_box3){{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
}
