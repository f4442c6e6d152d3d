// WebGPU device setup for the compute backend: one adapter and device per worker.
//
//     const gpu = await openDevice();          // {device, adapterName, software} or {reason}
//     if (gpu.device) new GpuSimulation(gpu.device, setup, arrays);

/// Requests an adapter and a device with the storage-buffer count the passes need (8 per stage). Resolves
/// to {device, adapterName, software}, or {reason} (one line) when WebGPU is missing or gives no adapter.
/// `software`: a CPU adapter (the fallback flag, or a name such as SwiftShader's or llvmpipe's).
export async function openDevice() {
  const gpu = self.navigator && self.navigator.gpu;
  if (!gpu) return { reason: 'this browser has no WebGPU (navigator.gpu)' };
  let adapter = null;
  try {
    adapter = await gpu.requestAdapter({ powerPreference: 'high-performance' });
  } catch (e) {
    return { reason: `WebGPU adapter request failed: ${e.message || e}` };
  }
  if (!adapter) return { reason: 'navigator.gpu gives no adapter' };
  if (adapter.limits.maxStorageBuffersPerShaderStage < 8) {
    return { reason: `the WebGPU adapter offers ${adapter.limits.maxStorageBuffersPerShaderStage} storage buffers per stage; the passes need 8` };
  }
  const info = adapter.info || (adapter.requestAdapterInfo ? await adapter.requestAdapterInfo() : {});
  const adapterName = info.description || [info.vendor, info.architecture, info.device].filter(Boolean).join(' ') || 'unknown adapter';
  const device = await adapter.requestDevice({
    requiredLimits: {
      maxStorageBuffersPerShaderStage: 8,
      maxStorageBufferBindingSize: adapter.limits.maxStorageBufferBindingSize,
      maxBufferSize: adapter.limits.maxBufferSize,
    },
  });
  device.addEventListener('uncapturederror', (e) => console.error(`rivulet: WebGPU: ${e.error.message}`));
  device.lost.then((l) => console.warn(`rivulet: WebGPU device lost: ${l.message}`));
  const software = Boolean(info.isFallbackAdapter ?? adapter.isFallbackAdapter) ||
    /swiftshader|llvmpipe|lavapipe|software|microsoft basic render/i.test(adapterName);
  return { device, adapterName, software };
}
