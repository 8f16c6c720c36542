"""The built-in functions of the programs' GLSL 3.30 core as Mesa compiles it (deprecated textures, noise):
Mesa lets a shader define its own, which the framework then calls, so a submission may declare none."""
# Built-ins that read other fragments: a probe's neighbouring cases are unrelated, a picture's not.
NEIGHBOUR_FUNCTIONS = frozenset("""dFdx dFdy dFdxFine dFdyFine dFdxCoarse dFdyCoarse fwidth fwidthFine
    fwidthCoarse interpolateAtCentroid interpolateAtSample interpolateAtOffset""".split())

BUILTIN_FUNCTIONS = NEIGHBOUR_FUNCTIONS | frozenset("""radians degrees sin cos tan asin acos atan sinh
    cosh tanh asinh acosh atanh pow exp log exp2 log2 sqrt inversesqrt abs sign floor trunc round
    roundEven ceil fract mod modf min max clamp mix step smoothstep isnan isinf floatBitsToInt
    floatBitsToUint intBitsToFloat uintBitsToFloat length distance dot cross normalize faceforward
    reflect refract matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual
    greaterThan greaterThanEqual equal notEqual any all not textureSize texture textureProj textureLod
    textureOffset texelFetch texelFetchOffset textureProjOffset textureLodOffset textureProjLod
    textureProjLodOffset textureGrad textureGradOffset textureProjGrad textureProjGradOffset texture1D
    texture1DProj texture1DLod texture1DProjLod texture2D texture2DProj texture2DLod texture2DProjLod
    texture3D texture3DProj texture3DLod texture3DProjLod texture2DRect texture2DRectProj textureCube
    textureCubeLod shadow1D shadow2D shadow1DProj shadow2DProj shadow1DLod shadow2DLod shadow1DProjLod
    shadow2DProjLod shadow2DRect shadow2DRectProj noise1 noise2 noise3 noise4""".split())
