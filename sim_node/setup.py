"""Packaging of sim_node (ament_python): colcon builds it into lib/sim_node/."""

from setuptools import find_packages, setup

PACKAGE = 'sim_node'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='Simulator of the CS Freiburg mid-size robots: world, perception, sim node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = sim_node.node:main',
            'bench = sim_node.bench:main',
            'render = sim_node.render:main',
        ],
    },
)
