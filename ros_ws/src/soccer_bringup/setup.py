"""Packaging of soccer_bringup (ament_python): colcon builds it into lib/soccer_bringup/."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'soccer_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/launch', ['launch/soccer.launch.py']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='Bring-up of the soccer agent graph: launcher, launch file, demo, benchmarks.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'demo = soccer_bringup.demo:main',
            'soccer = soccer_bringup.launcher:main',
            'bench = soccer_bringup.bench:main',
            'render_bag = soccer_bringup.render_bag:main',
            'bag_bench = soccer_bringup.bag_bench:main',
            'soak = soccer_bringup.soak:main',
            'foxglove_bridge = soccer_bringup.foxglove_bridge:main',
        ],
    },
)
