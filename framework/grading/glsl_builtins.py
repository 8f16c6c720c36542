"""The names of GLSL's built-in functions (the OpenGL Shading Language 4.50 specification,
chapter 8, with the compatibility profile's texture functions and the noise functions).

Mesa accepts a shader's own definition of a built-in, and the calls compiled after it, the
framework's included, then run the shader's version: a submission may not declare any of them
(submission_rules.check_top_level)."""
from __future__ import annotations

_BY_SECTION = {
    "angle and trigonometry": "radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh",
    "exponential": "pow exp log exp2 log2 sqrt inversesqrt",
    "common": "abs sign floor trunc round roundEven ceil fract mod modf min max clamp mix step "
              "smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat uintBitsToFloat "
              "fma frexp ldexp",
    "packing": "packUnorm2x16 packSnorm2x16 packUnorm4x8 packSnorm4x8 unpackUnorm2x16 unpackSnorm2x16 "
               "unpackUnorm4x8 unpackSnorm4x8 packHalf2x16 unpackHalf2x16 packDouble2x32 unpackDouble2x32",
    "geometric": "length distance dot cross normalize faceforward reflect refract ftransform",
    "matrix": "matrixCompMult outerProduct transpose determinant inverse",
    "vector relational": "lessThan lessThanEqual greaterThan greaterThanEqual equal notEqual any all not",
    "integer": "uaddCarry usubBorrow umulExtended imulExtended bitfieldExtract bitfieldInsert "
               "bitfieldReverse bitCount findLSB findMSB",
    "texture": "textureSize textureQueryLod textureQueryLevels textureSamples texture textureProj "
               "textureLod textureOffset texelFetch texelFetchOffset textureProjOffset textureLodOffset "
               "textureProjLod textureProjLodOffset textureGrad textureGradOffset textureProjGrad "
               "textureProjGradOffset textureGather textureGatherOffset textureGatherOffsets",
    "texture, compatibility profile": "texture1D texture1DProj texture1DLod texture1DProjLod texture2D "
                                      "texture2DProj texture2DLod texture2DProjLod texture3D texture3DProj "
                                      "texture3DLod texture3DProjLod textureCube textureCubeLod shadow1D "
                                      "shadow2D shadow1DProj shadow2DProj shadow1DLod shadow2DLod "
                                      "shadow1DProjLod shadow2DProjLod",
    "atomic counter": "atomicCounterIncrement atomicCounterDecrement atomicCounter atomicCounterAdd "
                      "atomicCounterSubtract atomicCounterMin atomicCounterMax atomicCounterAnd "
                      "atomicCounterOr atomicCounterXor atomicCounterExchange atomicCounterCompSwap",
    "atomic memory": "atomicAdd atomicMin atomicMax atomicAnd atomicOr atomicXor atomicExchange atomicCompSwap",
    "image": "imageSize imageSamples imageLoad imageStore imageAtomicAdd imageAtomicMin imageAtomicMax "
             "imageAtomicAnd imageAtomicOr imageAtomicXor imageAtomicExchange imageAtomicCompSwap",
    "fragment processing": "dFdx dFdy dFdxFine dFdyFine dFdxCoarse dFdyCoarse fwidth fwidthFine "
                           "fwidthCoarse interpolateAtCentroid interpolateAtSample interpolateAtOffset",
    "noise": "noise1 noise2 noise3 noise4",
    "geometry shader": "EmitStreamVertex EndStreamPrimitive EmitVertex EndPrimitive",
    "shader invocation control and memory": "barrier memoryBarrier memoryBarrierAtomicCounter "
                                            "memoryBarrierBuffer memoryBarrierShared memoryBarrierImage "
                                            "groupMemoryBarrier",
}

BUILTIN_FUNCTIONS: frozenset[str] = frozenset(name for names in _BY_SECTION.values() for name in names.split())

# Built-ins that read other fragments (derivatives, interpolation at other positions): with
# them a function could tell a probe's unrelated cases in neighbouring pixels from a picture.
NEIGHBOUR_FUNCTIONS: frozenset[str] = frozenset(_BY_SECTION["fragment processing"].split())
