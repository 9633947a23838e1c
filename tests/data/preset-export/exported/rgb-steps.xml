<?xml version="1.0" encoding="UTF-8"?>
<MRML>
  <VolumeProperty selected="false" hideFromEditors="false" name="RGB with steps" gradientOpacity="4 0 1 255 1" userTags="" specularPower="32" scalarOpacity="14 -100 0 0 0 50 0.4 250 0.4 250 0.9 300 0.1 500 0.1" id="vtkMRMLVolumePropertyNode1" specular="0.3" shade="1" ambient="0.2" colorTransfer="24 -100 0.2 0.4 0.6 -50 0.2 0.4 0.6 100 1 0 0 100 0 1 0 450 0.5 0.5 1 500 0.5 0.5 1" selectable="true" diffuse="0.7" interpolation="1" effectiveRange="-100 500"/>
</MRML>
