/* Every area's scene registration, called once by dgs_register_all(). */
#include "scene.h"

void dgs_register_core(void);
void dgs_register_effect_fog(void);
void dgs_register_effect_projector(void);
void dgs_register_effect_shadow(void);
void dgs_register_effect_billboard(void);
void dgs_register_effect_envmap(void);
void dgs_register_effect_bump(void);
void dgs_register_fluid2d(void);
void dgs_register_fluid3d(void);
void dgs_register_volume(void);
void dgs_register_showcase(void);
void dgs_register_showcase_room(void);

void dgs_register_all(void) {
    static int done;
    if (done) return;
    done = 1;
    dgs_register_showcase_room(); /* first: the gallery, the viewer and the web page open on it */
    dgs_register_core();
    dgs_register_showcase();
    dgs_register_effect_projector();
    dgs_register_effect_shadow();
    dgs_register_effect_billboard();
    dgs_register_effect_envmap();
    dgs_register_effect_bump();
    dgs_register_effect_fog();
    dgs_register_fluid2d();
    dgs_register_fluid3d();
    dgs_register_volume();
}
