// How the smooth varyings are interpolated (scene option shading.interpolation). A qualifier
// cannot be a specialization constant, so build.rs compiles every stage that includes this
// file twice: as is (perspective-correct, GLSL's default) and with SCREEN_LINEAR defined
// (noperspective: linear in screen space, after the perspective divide).
#ifdef SCREEN_LINEAR
#define INTERPOLATED noperspective
#else
#define INTERPOLATED smooth
#endif
