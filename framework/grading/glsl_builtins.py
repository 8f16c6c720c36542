"""GLSL's built-in functions (GLSL 4.50, chapter 8, with the compatibility profile's textures and
noise). Mesa lets a shader define its own, which the framework's calls compiled after it then
run: a submission may declare none of them (submission_rules.check_declarations)."""
from __future__ import annotations

# Built-ins that read other fragments: a probe's neighbouring cases are unrelated, a picture's not.
NEIGHBOUR_FUNCTIONS: frozenset[str] = frozenset("""
    dFdx dFdy dFdxFine dFdyFine dFdxCoarse dFdyCoarse fwidth fwidthFine fwidthCoarse
    interpolateAtCentroid interpolateAtSample interpolateAtOffset
""".split())

BUILTIN_FUNCTIONS: frozenset[str] = NEIGHBOUR_FUNCTIONS | frozenset("""
    radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2 log2 sqrt
    inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp mix step smoothstep isnan
    isinf floatBitsToInt floatBitsToUint intBitsToFloat uintBitsToFloat fma frexp ldexp packUnorm2x16 packSnorm2x16
    packUnorm4x8 packSnorm4x8 unpackUnorm2x16 unpackSnorm2x16 unpackUnorm4x8 unpackSnorm4x8 packHalf2x16
    unpackHalf2x16 packDouble2x32 unpackDouble2x32 length distance dot cross normalize faceforward reflect refract
    ftransform matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
    greaterThanEqual equal notEqual any all not uaddCarry usubBorrow umulExtended imulExtended bitfieldExtract
    bitfieldInsert bitfieldReverse bitCount findLSB findMSB textureSize textureQueryLod textureQueryLevels
    textureSamples texture textureProj textureLod textureOffset texelFetch texelFetchOffset textureProjOffset
    textureLodOffset textureProjLod textureProjLodOffset textureGrad textureGradOffset textureProjGrad
    textureProjGradOffset textureGather textureGatherOffset textureGatherOffsets texture1D texture1DProj
    texture1DLod texture1DProjLod texture2D texture2DProj texture2DLod texture2DProjLod texture3D texture3DProj
    texture3DLod texture3DProjLod textureCube textureCubeLod shadow1D shadow2D shadow1DProj shadow2DProj shadow1DLod
    shadow2DLod shadow1DProjLod shadow2DProjLod atomicCounterIncrement atomicCounterDecrement atomicCounter
    atomicCounterAdd atomicCounterSubtract atomicCounterMin atomicCounterMax atomicCounterAnd atomicCounterOr
    atomicCounterXor atomicCounterExchange atomicCounterCompSwap atomicAdd atomicMin atomicMax atomicAnd atomicOr
    atomicXor atomicExchange atomicCompSwap imageSize imageSamples imageLoad imageStore imageAtomicAdd
    imageAtomicMin imageAtomicMax imageAtomicAnd imageAtomicOr imageAtomicXor imageAtomicExchange
    imageAtomicCompSwap noise1 noise2 noise3 noise4 EmitStreamVertex EndStreamPrimitive EmitVertex EndPrimitive
    barrier memoryBarrier memoryBarrierAtomicCounter memoryBarrierBuffer memoryBarrierShared memoryBarrierImage
    groupMemoryBarrier
""".split())
